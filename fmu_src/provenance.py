"""Who made the FMU and under which licences (build time).

An FMU redistributes code: ours (the slave, the runtime and ``ancf_model``, MIT) and
PythonFMU's (its prebuilt binaries and its Python package in ``resources/``, MIT).
Both licences require their text to travel with every copy, so :func:`licenses` collects
them for the FMU's ``documentation/licenses/``; :data:`ATTRIBUTES` are the matching
``fmiModelDescription`` attributes.
"""
from __future__ import annotations

from importlib import metadata
from pathlib import Path
from typing import NamedTuple

from ancf_model import __version__

#: folder of the licence texts inside the FMU's ``documentation/``
LICENSE_FOLDER = "licenses"
#: ``fmiModelDescription`` attributes: the package version (its single source is
#: ``ancf_model.__version__``, which pyproject.toml reads too), authors and licence
ATTRIBUTES = {
    "version": __version__,
    "author": "ancf-fmu developers",
    "copyright": "Copyright (c) 2026 ancf-fmu developers",
    "license": f"MIT (see documentation/{LICENSE_FOLDER}/)",
}
#: our distribution, the file name of its licence in the FMU and what that covers
_OURS = ("ancf-fmu", "ancf-fmu-LICENSE.txt",
         "ancf-fmu (MIT): everything in this FMU that is not PythonFMU's")
#: the bundled third-party code: distribution name -> (file name in the FMU, what it covers)
_BUNDLED = {"pythonfmu": ("PythonFMU-LICENSE.txt",
                          "PythonFMU (MIT): what this FMU takes from PythonFMU, its "
                          "Python package in resources/ and any of its prebuilt "
                          "binaries in binaries/")}


class License(NamedTuple):
    """One licence text of the FMU."""

    file: str  #: file name in ``documentation/licenses/``
    covers: str  #: who, under which licence, for which part of the FMU (plain text)
    text: str


def distribution_license(name: str) -> str:
    """Licence text of an installed distribution, read from its metadata.

    Parameters
    ----------
    name : str
        Distribution name (e.g. ``"pythonfmu"``).

    Raises
    ------
    RuntimeError
        If the distribution is not installed or ships no licence file: an FMU must not be
        built without the licence of code it redistributes.
    """
    try:
        dist = metadata.distribution(name)
    except metadata.PackageNotFoundError:
        raise RuntimeError(f"the distribution {name!r} is not installed; its licence "
                           "text cannot be bundled") from None
    # PEP 639 (metadata 2.4) keeps License-File paths under .dist-info/licenses/, older
    # wheels at the top of .dist-info/
    for entry in dist.metadata.get_all("License-File") or ():
        for candidate in (f"licenses/{entry}", entry):
            text = dist.read_text(candidate)
            if text:
                return text
    raise RuntimeError(f"the installed distribution {name} {dist.version} carries no "
                       "licence file (License-File in its metadata); its licence text "
                       "cannot be bundled")


def licenses(project_root: Path, native: bool = False) -> list:
    """The licence texts to put into the FMU.

    Parameters
    ----------
    project_root : Path
        The folder of ``build_fmu.py``.  In a source checkout (it holds
        ``pyproject.toml``) our licence is its ``LICENSE``; in an installed copy
        (site-packages) it is read from the ``ancf-fmu`` distribution's metadata.
    native : bool
        The FMU ships the native binary, compiled against the FMI 2.0 headers
        (2-clause BSD, Modelica Association): their notice is added.

    Returns
    -------
    list of License
        Ours first, then the bundled third-party code's.
    """
    name, file_name, covers = _OURS
    if (project_root / "pyproject.toml").is_file():
        ours = (project_root / "LICENSE").read_text(encoding="utf-8")
    else:
        ours = distribution_license(name)
    found = [License(file_name, covers, ours)] + [
        License(file, what, distribution_license(dist))
        for dist, (file, what) in _BUNDLED.items()]
    if native:
        from .native_binary import headers_license

        found.append(License("FMI2-headers-LICENSE.txt", "FMI 2.0 headers (2-clause BSD, "
                             "Modelica Association): compiled into binaries/linux64",
                             headers_license()))
    return found
