"""Build the ANCF beam or plate as an FMI 2.0 co-simulation FMU with pythonfmu.

Usage::

    build_fmu [--element beam2d|beam3d] [--elements N] [--root support|prescribed]
              [--output DIR|FILE.fmu]
    build_fmu --element plate48|plate36|triangle27 [--nx NX] [--ny NY]
              [--output DIR|FILE.fmu]
    build_fmu --companion MassSpringDamper|Cart|PDController [--output DIR|FILE.fmu]

(the console script of ``pip install .``; also ``python -m build_fmu`` or ``python
build_fmu.py`` in a checkout) prints the path of the FMU (``DIR/AncfBeam2D.fmu`` or
``DIR/AncfBeam3D.fmu``; ``--root prescribed``, a beam whose root is driven by inputs:
``DIR/AncfBeam2DCarried.fmu``, ``DIR/AncfBeam3DCarried.fmu``; a plate:
``DIR/AncfPlate48.fmu``, ``DIR/AncfPlate36.fmu``, ``DIR/AncfTriangle27.fmu``; or the file
named).  The same as a function: :func:`build`.  ``ancf_model`` and ``fmu_src`` are found
next to this file, in a checkout and in site-packages alike.

What the build does on top of ``pythonfmu build``:

* the slave script ``fmu_src/slave.py`` becomes the module ``ancf_beam_<digest>`` and the
  runtime ``fmu_src/runtime`` plus the ``ancf_model`` library (as its subpackage) the
  package ``_ancf_fmu_<digest>``, where ``<digest>`` hashes all bundled sources and the
  build options: pythonfmu runs every FMU of a process in one interpreter and reuses a
  module by name, so two different FMUs must not share names;
* ``resources/ancf_fmu.json`` carries the variable table (``fmu_src/variables.py``),
  ``resources/requirements.txt`` the Python requirements, ``documentation/index.html``
  the documentation and ``documentation/licenses/`` our licence and PythonFMU's
  (``fmu_src/provenance.py``);
* the compiled time loop's kernels ship as a package named by their content,
  ``resources/_ancf_jit_<sha256>/``, with numba's cache made by running the bundled code
  in a clean interpreter (``fmu_src/compiled.py``);
* modelDescription.xml is completed with lxml (``fmu_src/model_description.py``),
  including ``version`` (``ancf_model.__version__``), ``author``, ``copyright`` and
  ``license`` (``fmu_src/provenance.py``).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path

import pythonfmu
from pythonfmu.builder import FmuBuilder

from fmu_src import compiled, model_description, native_binary, provenance, pythonfmu_binary
from fmu_src.companions import COMPANIONS
from fmu_src.runtime.models import ROOTS
from fmu_src.specs import beam_spec, companion_spec, plate_spec
from fmu_src.variables import ELEMENTS, PLATES

HERE = Path(__file__).resolve().parent
LIBRARY = HERE / "ancf_model"
RUNTIME = HERE / "fmu_src" / "runtime"
SLAVE = HERE / "fmu_src" / "slave.py"
LINUX_BINARY = (Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64"
                / "libpythonfmu-export.so")
REQUIREMENTS = HERE / "fmu_src" / "requirements.txt"
CONFIG_NAME = "ancf_fmu.json"
BINARIES = ("auto", "native", "pythonfmu")
EXPERIMENT = {"startTime": 0.0, "stopTime": 1.0, "stepSize": 1e-3}
_ABSOLUTE_FROM = re.compile(r"^(\s*)from\s+ancf_model(?=[\s.])", re.MULTILINE)
_ABSOLUTE_IMPORT = re.compile(r"^\s*import\s+ancf_model\b", re.MULTILINE)


def _sources(root: Path) -> list:
    """Files of a package to bundle (sources and any data; no byte code)."""
    return sorted(p for p in root.rglob("*") if p.is_file() and p.suffix != ".pyc"
                  and "__pycache__" not in p.parts)


def _digest(options: str) -> str:
    """Hash of everything that ends up as code in the FMU, plus the build options."""
    sha = hashlib.sha256(f"{options}:{pythonfmu.__version__}".encode()
                         + LINUX_BINARY.read_bytes() + native_binary.SOURCE.read_bytes())
    files = [("slave", SLAVE)] + [(f"runtime/{p.relative_to(RUNTIME)}", p)
                                  for p in _sources(RUNTIME)]
    files += [(f"ancf_model/{p.relative_to(LIBRARY)}", p) for p in _sources(LIBRARY)]
    for label, path in files:
        sha.update(label.encode() + b"\0" + path.read_bytes() + b"\0")
    return sha.hexdigest()[:12]


def _copy_package(source: Path, target: Path, package: str) -> None:
    """Copy a package; absolute ``from ancf_model`` imports are re-rooted in the copy."""
    for path in _sources(source):
        dest = target / path.relative_to(source)
        dest.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix != ".py":
            shutil.copyfile(path, dest)
            continue
        text = path.read_text(encoding="utf-8")
        if _ABSOLUTE_IMPORT.search(text):
            raise RuntimeError(f"{path}: 'import ancf_model' cannot be bundled; use "
                               "relative imports inside the package")
        dest.write_text(_ABSOLUTE_FROM.sub(rf"\1from {package}.ancf_model", text),
                        encoding="utf-8")


def _stage(stage: Path, spec: dict, binary: str) -> dict:
    """Write the slave script, project files and documentation of ``spec`` into
    ``stage``."""
    identifier, table = spec["identifier"], spec["table"]
    digest = _digest(f"{spec['options']}:{binary}")
    module, package = f"ancf_beam_{digest}", f"_ancf_fmu_{digest}"
    config = {"format": "ancf-fmu-config", "version": 1, "model_identifier": identifier,
              **{k: spec[k] for k in ("element", "dim", "n_elements", "cells", "model",
                                      "sizes", "runtime", "description") if k in spec},
              "package": package, "slave_module": module,
              "slave_class": "AncfBeamSlave", "binary": binary,
              "pystate_fix": pythonfmu_binary.pystate_fix(LINUX_BINARY)
              if binary == "pythonfmu" else None,
              "variables": [v.to_json() for v in table]}
    for sub in ("script", "project", "doc", "out"):
        (stage / sub).mkdir()
    script = stage / "script" / f"{module}.py"
    shutil.copyfile(SLAVE, script)
    project = stage / "project"
    _copy_package(RUNTIME, project / package, package)
    _copy_package(LIBRARY, project / package / "ancf_model", package)
    kernels = []
    if spec["runtime"] == "beam":  # the compiled loop's kernels and numba's cache
        kernels.append(compiled.ship(project, package, spec["element"])[0])
    (project / CONFIG_NAME).write_text(json.dumps(config, indent=1), encoding="utf-8")
    shutil.copyfile(REQUIREMENTS, project / "requirements.txt")
    licenses = provenance.licenses(HERE, native=binary == "native")
    (stage / "doc" / provenance.LICENSE_FOLDER).mkdir()
    for lic in licenses:
        (stage / "doc" / provenance.LICENSE_FOLDER / lic.file).write_text(
            lic.text, encoding="utf-8")
    (stage / "doc" / "index.html").write_text(spec["page"](licenses, binary),
                                              encoding="utf-8")
    return {"script": script, "module": module, "package": package, "table": table,
            "identifier": identifier, "description": spec["description"],
            "project": [project / package, project / CONFIG_NAME,
                        project / "requirements.txt", *kernels]}


def _run_pythonfmu(staged: dict, stage: Path) -> Path:
    """``FmuBuilder.build_FMU`` without leaving its imports behind in this process."""
    script_dir = str(staged["script"].parent)
    path_before, modules_before = list(sys.path), set(sys.modules)
    try:
        return Path(FmuBuilder.build_FMU(
            staged["script"], dest=stage / "out", project_files=staged["project"],
            documentation_folder=stage / "doc",
            canHandleVariableCommunicationStepSize=True, canGetAndSetFMUstate=True,
            canSerializeFMUstate=True))
    finally:
        sys.path[:] = [p for p in sys.path if p != script_dir or p in path_before]
        for name in set(sys.modules) - modules_before:
            if name.split(".")[0] in (staged["module"], staged["package"]):
                del sys.modules[name]


def _rewrite(built: Path, target: Path, replace: dict) -> None:
    """Copy the FMU, with the members named in ``replace`` (name -> bytes) replaced."""
    tmp = target.with_name(target.name + ".part")
    with zipfile.ZipFile(built) as src, \
            zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            if info.filename not in replace:
                dst.writestr(info.filename, src.read(info))
        for name, data in replace.items():
            dst.writestr(name, data)
    tmp.replace(target)


def _binary_kind(binary: str) -> str:
    """``"native"`` or ``"pythonfmu"`` for the ``binary`` argument of :func:`build`."""
    if binary not in BINARIES:
        raise ValueError(f"binary must be one of {BINARIES}, got {binary!r}")
    if binary != "auto":
        return binary
    native = sys.platform.startswith("linux") and native_binary.compiler() is not None
    return "native" if native else "pythonfmu"


def build(element: str = "beam2d", n_elements: int = 8, output="dist",
          binary: str = "auto", root: str = "support", *, nx: int = 4,
          ny: int = 2) -> Path:
    """Build the FMU.

    Parameters
    ----------
    element : str
        ``"beam2d"`` (model identifier ``AncfBeam2D``), ``"beam3d"`` (``AncfBeam3D``), or
        a plate: ``"plate48"`` (``AncfPlate48``), ``"plate36"`` (``AncfPlate36``),
        ``"triangle27"`` (``AncfTriangle27``).
    n_elements : int
        Number of beam elements (>= 1; beams only).
    output : str or Path
        Output directory (created if needed; an FMU of the same model identifier
        already there is replaced), or a file name ending in ``.fmu`` (its directory
        created if needed).
    binary : {"auto", "native", "pythonfmu"}
        The linux64 binary: ``"native"`` compiles the project's own
        (``fmu_src/native/ancf_fmi2.c``, needs a C compiler), ``"pythonfmu"`` ships
        PythonFMU 0.7's with the project's work-arounds (only for the exact build of
        it whose sha256 is known); ``"auto"``: native where a compiler exists.  The
        win64 binary is PythonFMU's in both cases.
    root : {"support", "prescribed"}
        ``"support"``: the root is held by the FMU's ``support`` parameter;
        ``"prescribed"``: a carried beam, its root driven by the inputs ``root.*``
        (model identifier ``AncfBeam2DCarried``/``AncfBeam3DCarried``); plates
        ``"support"`` only.
    nx, ny : int
        Plates: cells along x and y (>= 1 each; ``triangle27`` splits each cell into
        two triangles).

    Returns
    -------
    Path
        ``output/<model identifier>.fmu``, or ``output`` if it names a file.
    """
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {sorted(ELEMENTS)}, got {element!r}")
    if element in PLATES:
        if root != "support":
            raise ValueError(f"root must be 'support' for a plate, got {root!r}")
        return _build(plate_spec(element, nx, ny), output, _binary_kind(binary))
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 1:
        raise ValueError(f"n_elements must be an integer >= 1, got {n_elements!r}")
    if root not in ROOTS:
        raise ValueError(f"root must be one of {ROOTS}, got {root!r}")
    return _build(beam_spec(element, n_elements, root), output, _binary_kind(binary))


def build_companion(name: str, output="dist", binary: str = "auto") -> Path:
    """Build a companion FMU of a coupled system (``fmu_src/companions.py``).

    Parameters
    ----------
    name : {"MassSpringDamper", "Cart", "PDController"}
        The model identifier.
    output, binary
        As for :func:`build`.

    Returns
    -------
    Path
        ``output/<name>.fmu``, or ``output`` if it names a file.
    """
    if name not in COMPANIONS:
        raise ValueError(f"companion must be one of {sorted(COMPANIONS)}, got {name!r}")
    return _build(companion_spec(name), output, _binary_kind(binary))


def _build(spec: dict, output, kind: str) -> Path:
    """Stage, build with pythonfmu, complete modelDescription.xml, write the FMU."""
    output = Path(output)
    folder = output.parent if output.suffix == ".fmu" else output
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="ancf_fmu_build_") as tmp:
        stage = Path(tmp)
        staged = _stage(stage, spec, kind)
        replace = {}
        if kind == "native":
            so = native_binary.compile_binary(stage / "native.so")
            replace[f"binaries/linux64/{staged['identifier']}.so"] = so.read_bytes()
        built = _run_pythonfmu(staged, stage)
        with zipfile.ZipFile(built) as fmu:
            xml = fmu.read("modelDescription.xml")
        xml = model_description.finalize(xml, staged["table"], staged["description"],
                                         EXPERIMENT)
        target = output if output.suffix == ".fmu" else \
            output / f"{staged['identifier']}.fmu"
        _rewrite(built, target, dict(replace, **{"modelDescription.xml": xml}))
    return target


def _n_elements(text: str) -> int:
    """``--elements``, ``--nx``, ``--ny``: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def _output_dir(text: str) -> Path:
    """``--output``: a directory, a path where one can be created, or a ``.fmu`` file
    name in one (an existing directory named ``*.fmu`` is refused)."""
    path = Path(text)
    if path.suffix == ".fmu":
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text!r} is a directory, not an FMU file")
        return _output_dir(str(path.parent)) / path.name
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        what = "is" if existing == path else f"is below {existing}, which is"
        raise argparse.ArgumentTypeError(f"{text!r} {what} not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"{str(existing)!r} is not writable")
    return path


def main(argv=None, prog=None) -> None:
    """Command line entry point: build and print the FMU's path.

    Mistakes (a bad option, an output that is a file or cannot be written) end with an
    argparse message and exit code 2, without a traceback.  ``prog`` names the command in
    messages (``ancf build`` passes its own).
    """
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--element", choices=sorted(ELEMENTS), default="beam2d",
                        help="beam element (beam3d: spatial cable) or plate element "
                             "(plate48, plate36, triangle27: a rectangular plate)")
    parser.add_argument("--elements", type=_n_elements, default=8, metavar="N",
                        help="number of beam elements (>= 1)")
    parser.add_argument("--nx", type=_n_elements, default=4, metavar="NX",
                        help="plates: cells along x (>= 1)")
    parser.add_argument("--ny", type=_n_elements, default=2, metavar="NY",
                        help="plates: cells along y (>= 1; odd: the tip interpolated)")
    parser.add_argument("--binary", choices=BINARIES, default="auto",
                        help="linux64 binary: the project's own (native, compiled with "
                             "the system C compiler), PythonFMU 0.7's, or native where "
                             "a compiler exists")
    parser.add_argument("--root", choices=ROOTS, default="support",
                        help="root held by the 'support' parameter, or driven by the "
                             "root.* inputs (a carried beam: *Carried.fmu)")
    parser.add_argument("--companion", choices=sorted(COMPANIONS), default=None,
                        help="build this companion FMU of a coupled system instead of a "
                             "beam (the beam options are ignored)")
    parser.add_argument("--output", type=_output_dir, default="dist", metavar="DIR|FILE",
                        help="output directory (created if needed) or file name ending "
                             "in .fmu")
    args = parser.parse_args(argv)
    folder = args.output.parent if args.output.suffix == ".fmu" else args.output
    try:  # what os.access cannot see (read-only or special file systems, root)
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        parser.error(f"argument --output: cannot write to {str(folder)!r}: "
                     f"{exc.strerror or exc}")
    try:
        if args.companion:
            fmu = build_companion(args.companion, args.output, args.binary)
        else:
            fmu = build(args.element, args.elements, args.output, args.binary, args.root,
                        nx=args.nx, ny=args.ny)
    except ValueError as exc:
        parser.error(str(exc))
    except RuntimeError as exc:  # e.g. a bundled distribution without its licence
        parser.exit(1, f"{parser.prog}: error: {exc}\n")
    print(fmu)


if __name__ == "__main__":
    main()
