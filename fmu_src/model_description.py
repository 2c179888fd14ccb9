"""Post-processing of the modelDescription.xml written by pythonfmu (build time).

pythonfmu 0.7 writes names, causalities and start values only.  :func:`finalize` adds
what FMI 2.0 and its checkers expect: ``UnitDefinitions`` and a ``unit`` on every Real,
``min``/``max`` ranges, descriptions, a ``DefaultExperiment``, the co-simulation
capabilities, the ``version``, ``author``, ``copyright`` and ``license`` attributes
(:mod:`fmu_src.provenance`), and a complete ``ModelStructure``:

* ``Outputs`` with ``dependencies=""``: no direct feed-through.  Inputs act through the
  next ``doStep`` only; outputs read between steps never change when inputs are set.
  An output whose binding says ``"feedthrough"`` (the PD controller's force) depends
  directly on every input instead.
* ``InitialUnknowns``: every output (all have ``initial="calculated"``), without a
  ``dependencies`` attribute, i.e. they may depend on every parameter and input - true,
  since the initial support reaction depends on the initial loads.
"""
from __future__ import annotations

from typing import Iterable

from lxml import etree

from .provenance import ATTRIBUTES
from .variables import UNITS, Variable

#: order of the optional children of fmiModelDescription (FMI 2.0 schema)
_ORDER = ("ModelExchange", "CoSimulation", "UnitDefinitions", "TypeDefinitions",
          "LogCategories", "DefaultExperiment", "VendorAnnotations", "ModelVariables",
          "ModelStructure")
_CAPABILITIES = {
    "needsExecutionTool": "true",  # a Python interpreter with numpy and scipy
    "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
}


def _number(value) -> str:
    """Shortest text that reads back as the same double (or the integer)."""
    return str(value) if isinstance(value, int) else repr(float(value))


def _units() -> etree._Element:
    node = etree.Element("UnitDefinitions")
    for name, exponents in UNITS.items():
        unit = etree.SubElement(node, "Unit", name=name)
        etree.SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
    return node


def _insert(root: etree._Element, node: etree._Element) -> None:
    """Insert ``node`` as a child of ``root`` at its schema position."""
    rank = _ORDER.index(node.tag)
    for i, child in enumerate(root):
        if child.tag in _ORDER and _ORDER.index(child.tag) > rank:
            root.insert(i, node)
            return
    root.append(node)


def _annotate(scalar: etree._Element, var: Variable) -> None:
    if scalar.get("name") != var.name:
        raise ValueError(f"modelDescription.xml has {scalar.get('name')!r} where "
                         f"{var.name!r} was expected")
    scalar.set("description", var.description)
    typed = scalar[0]
    if typed.tag != var.type:
        raise ValueError(f"{var.name} is {typed.tag} in modelDescription.xml, not {var.type}")
    if var.unit is not None:
        typed.set("unit", var.unit)
    for key in ("start", "min", "max"):
        value = getattr(var, key)
        if value is not None:
            typed.set(key, _number(value))


def _structure(variables: list) -> etree._Element:
    node = etree.Element("ModelStructure")
    outputs = [i + 1 for i, v in enumerate(variables) if v.causality == "output"]
    inputs = [str(i + 1) for i, v in enumerate(variables) if v.causality == "input"]
    out = etree.SubElement(node, "Outputs")
    for index in outputs:
        attributes = {"index": str(index), "dependencies": ""}
        if variables[index - 1].binding.get("feedthrough"):
            attributes = {"index": str(index), "dependencies": " ".join(inputs),
                          "dependenciesKind": " ".join(["dependent"] * len(inputs))}
        etree.SubElement(out, "Unknown", attributes)
    initial = etree.SubElement(node, "InitialUnknowns")
    for index in outputs:
        etree.SubElement(initial, "Unknown", index=str(index))
    return node


def finalize(xml: bytes, variables: Iterable[Variable], description: str,
             experiment: dict) -> bytes:
    """Complete a pythonfmu modelDescription.xml.

    Parameters
    ----------
    xml : bytes
        modelDescription.xml as written by pythonfmu.
    variables : iterable of Variable
        The variable table in value-reference order (must match the XML).
    description : str
        Model description text.
    experiment : dict
        ``DefaultExperiment`` attributes (``startTime``, ``stopTime``, ``stepSize``) [s].

    Returns
    -------
    bytes
        The new modelDescription.xml (UTF-8, with XML declaration).
    """
    variables = list(variables)
    parser = etree.XMLParser(remove_blank_text=True)
    root = etree.fromstring(xml, parser)
    root.set("description", description)
    for key, value in ATTRIBUTES.items():
        root.set(key, value)
    cosim = root.find("CoSimulation")
    for key, value in _CAPABILITIES.items():
        cosim.set(key, value)
    for tag in ("UnitDefinitions", "DefaultExperiment", "ModelStructure"):
        for old in root.findall(tag):
            root.remove(old)
    _insert(root, _units())
    _insert(root, etree.Element("DefaultExperiment",
                                {k: _number(v) for k, v in experiment.items()}))
    scalars = root.find("ModelVariables").findall("ScalarVariable")
    if len(scalars) != len(variables):
        raise ValueError(f"modelDescription.xml has {len(scalars)} variables, the table "
                         f"{len(variables)}")
    for scalar, var in zip(scalars, variables):
        _annotate(scalar, var)
    _insert(root, _structure(variables))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
