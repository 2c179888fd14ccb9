"""``help()`` answers every argument of the public API (the users issue).

Each function and class of ``ancf_model.__all__`` documents, numpydoc style, every
argument of its signature (a ``Parameters`` section, or ``Attributes`` for a result
class) and, for a function, what it returns.  Units and defaults are written in
those entries (reviewed by hand); this test keeps an argument from going undocumented.
"""
import inspect
import re

import pytest

import ancf_model as am


def sections(doc: str) -> dict:
    """Numpydoc section title -> its text."""
    parts = re.split(r"^(\w[\w ]*)\n-{3,}\n", doc, flags=re.M)
    return {title: text for title, text in zip(parts[1::2], parts[2::2])}


def documented(text: str) -> set:
    """Argument names of a Parameters/Attributes section (``a, b : type`` lines)."""
    names = set()
    for line in text.splitlines():
        if line and not line[0].isspace():
            names |= {n.strip().lstrip("*") for n in line.split(" : ")[0].split(",")}
    return names


def arguments(obj) -> set:
    """Names of the signature's arguments (``self`` left out)."""
    return {name for name in inspect.signature(obj).parameters if name != "self"}


PUBLIC = [getattr(am, name) for name in am.__all__]


@pytest.mark.parametrize("obj", [o for o in PUBLIC if inspect.isfunction(o)],
                         ids=lambda o: o.__name__)
def test_a_public_function_documents_its_arguments_and_result(obj):
    parts = sections(inspect.getdoc(obj))
    assert arguments(obj) <= documented(parts.get("Parameters", "")), obj.__name__
    assert "Returns" in parts, obj.__name__


# Model is made by the builders (straight_beam, rectangular_plate, ...), never by its
# constructor, whose fields are the precomputed tables; its docstring lists the public ones
BUILT_ONLY = (am.Model,)


@pytest.mark.parametrize("obj", [o for o in PUBLIC if inspect.isclass(o) and o not in BUILT_ONLY
                                 and not issubclass(o, Warning)], ids=lambda o: o.__name__)
def test_a_public_class_documents_its_arguments(obj):
    names = set()
    for cls in obj.__mro__[:-1]:  # a subclass's fields may be documented by its base
        parts = sections(inspect.getdoc(cls) or "")
        names |= documented(parts.get("Parameters", "")) | documented(parts.get("Attributes",
                                                                                 ""))
    assert arguments(obj) <= names, (obj.__name__, arguments(obj) - names)
