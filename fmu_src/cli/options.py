"""argparse value types and checks shared by the ``ancf`` subcommands.

Each type raises ``argparse.ArgumentTypeError``, so a bad value is a one-line
usage error with exit code 2, never a traceback.
"""
from __future__ import annotations

import argparse
import difflib
import math
import zipfile
from pathlib import Path


def _number(text: str, convert, accept, requirement: str):
    """``convert(text)`` if ``accept`` holds for it, else an ArgumentTypeError."""
    try:
        value = convert(text)
    except ValueError:
        value = None
    if value is None or not accept(value):
        raise argparse.ArgumentTypeError(f"must be {requirement}, got {text!r}")
    return value


def positive(text: str) -> float:
    """A finite number > 0."""
    return _number(text, float, lambda x: math.isfinite(x) and x > 0.0, "a finite number > 0")


def nonnegative(text: str) -> float:
    """A finite number >= 0."""
    return _number(text, float, lambda x: math.isfinite(x) and x >= 0.0,
                   "a finite number >= 0")


def finite(text: str) -> float:
    """A finite number."""
    return _number(text, float, math.isfinite, "a finite number")


def poisson(text: str) -> float:
    """A Poisson's ratio: a number in [0, 0.5)."""
    return _number(text, float, lambda x: 0.0 <= x < 0.5, "a number in [0, 0.5)")


def count(text: str) -> int:
    """An integer >= 1."""
    return _number(text, int, lambda n: n >= 1, "an integer >= 1")


def assignment(text: str) -> tuple:
    """``NAME=VALUE`` -> ``(NAME, VALUE)`` (both strings; converted per variable later)."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"must be NAME=VALUE, got {text!r}")
    return name.strip(), value.strip()


def fmu_file(text: str) -> Path:
    """An existing FMU (a zip archive with a modelDescription.xml)."""
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a file")
    try:
        with zipfile.ZipFile(path) as archive:
            archive.getinfo("modelDescription.xml")
    except (zipfile.BadZipFile, KeyError, OSError):
        raise argparse.ArgumentTypeError(f"{text!r} is not an FMU (a zip archive with a "
                                         "modelDescription.xml)") from None
    return path


def existing_file(text: str) -> Path:
    """A readable file."""
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a file")
    return path


def writable_file(text: str) -> Path:
    """A file path whose folder exists."""
    path = Path(text)
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"the folder of {text!r} does not exist")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
    return path


def image_file(text: str) -> Path:
    """A writable path ending in an image format matplotlib writes."""
    path = writable_file(text)
    if path.suffix.lower() not in (".png", ".pdf", ".svg", ".jpg", ".jpeg"):
        raise argparse.ArgumentTypeError(f"must end in .png, .pdf, .svg or .jpg, got {text!r}")
    return path


def movie_file(text: str) -> Path:
    """A writable path ending in .gif or .mp4 (this only where there is an ffmpeg)."""
    path = writable_file(text)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise argparse.ArgumentTypeError(f"must end in .gif or .mp4, got {text!r}")
    if path.suffix.lower() == ".mp4":
        from ancf_model.animation import ffmpeg_executable
        if ffmpeg_executable() is None:
            # said before the run, not after it (matplotlib's FFMpegWriter runs ffmpeg)
            raise argparse.ArgumentTypeError(
                f"{text!r}: an MP4 needs the ffmpeg program, on PATH or from pip install "
                "\"ancf-fmu[mp4]\" (imageio-ffmpeg), and there is none; write a .gif "
                "instead")
    return path


def typed_value(variable, text: str):
    """``text`` converted to the type of an fmpy model variable; ValueError if it cannot be."""
    kind = variable.type
    if kind == "Real":
        value = float(text)
        if math.isnan(value):
            raise ValueError("NaN is not a value")
        return value
    if kind in ("Integer", "Enumeration"):
        return int(text)
    if kind == "Boolean":
        lowered = text.lower()
        if lowered not in ("true", "false", "1", "0"):
            raise ValueError("a Boolean is true, false, 1 or 0")
        return lowered in ("true", "1")
    return text


def checked_values(md, assignments) -> dict:
    """``(NAME, VALUE)`` pairs checked against the model description, typed.

    Parameters
    ----------
    md : fmpy ModelDescription
    assignments : iterable of (str, str or number)
        Variable names and values (text as on the command line, or numbers).

    Returns
    -------
    dict
        Name -> value converted to the variable's type.

    Raises
    ------
    ValueError
        A name the FMU does not have (naming the closest names), a variable
        that cannot be set (an output, a calculated parameter, a constant) or
        a value of the wrong type.
    """
    variables = {v.name: v for v in md.modelVariables}
    values = {}
    for name, text in assignments or ():
        variable = variables.get(name)
        if variable is None:
            close = difflib.get_close_matches(name, variables, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise ValueError(f"the FMU has no variable {name!r}{hint}")
        if variable.causality not in ("parameter", "input") or variable.variability == "constant":
            raise ValueError(f"{name!r} cannot be set: it is a {variable.variability} "
                             f"{variable.causality}")
        try:
            values[name] = typed_value(variable, _text(text))
        except ValueError as exc:
            raise ValueError(f"{name}={text}: not a valid {variable.type} ({exc})") from None
    return values


def _text(value) -> str:
    """A value as text for :func:`typed_value` (an integral float as an integer)."""
    if isinstance(value, float) and value.is_integer():
        return repr(int(value)) if abs(value) < 2**53 else repr(value)
    return str(value)


def start_values(parser, md, assignments) -> dict:
    """``--set`` pairs checked by :func:`checked_values`; ``parser.error`` (exit code 2)
    for a bad one."""
    try:
        return checked_values(md, assignments)
    except ValueError as exc:
        parser.error(f"argument --set: {exc}")
