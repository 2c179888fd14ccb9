"""The compiled time loop in an FMU: its kernels and numba's cache, shipped.

numba's cache records each compiled function's module name, and an FMU
bundles the library under a name of its own (``_ancf_fmu_<digest>``, one
per build).  So ``build_fmu`` ships the compiled kernels
(``ancf_model/jit/kernels/``, self-contained) as a top-level package named
by their content, ``_ancf_jit_<sha256>``, which the bundled library imports
(``ancf_model/jit/kernels_package.txt``): every FMU built from the same
sources has the same kernel modules and hits the same cache.

:func:`ship` runs the exact bundled code in a clean interpreter (only the
staged project on its path) for a few steps, so that numba compiles the
kernels or loads them from the build user's cache (one directory per name
and content of the package, ``kernels/cache.py``), and copies the cache
files into the kernel package's ``numba_cache/`` (pythonfmu drops
``__pycache__`` folders, not this one).  At run time they are copied into
the host user's cache directory when missing there: a fresh extraction
directory, read-only or not, loads them on a host like the build host;
another CPU, Python or numba compiles once per user.  Without numba at
build time no cache ships; without numba at run time the FMU runs the
numpy path.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

WARM = r"""
import importlib, json, sys
am = importlib.import_module(sys.argv[1] + ".ancf_model")
if sys.argv[2] in am.plates.ELEMENTS:  # one compiled loop serves every plate element
    model = am.rectangular_plate(sys.argv[2], length=1.0, width=1.0, thickness=0.01, nx=1,
                                 ny=1, youngs_modulus=1e9, poisson_ratio=0.3, density=1e3,
                                 supports={"left": "clamped"})
    gravity = (0.0, 0.0, -9.81)
else:
    model = am.straight_beam("beam2d", length=1.0, n_elements=2, youngs_modulus=1e6,
                             density=1e3, area=1e-3, second_moment=1e-8)
    gravity = (0.0, -9.81)
res = am.simulate(model, 2e-4, 1e-4, gravity=gravity)
cache = am.jit.kernel_package().cache.directory() if res.stats["path"] == "numba" else None
print(json.dumps([res.stats["path"], res.stats["jit_reason"], str(cache)]))
"""
#: the bundled library's file that names the kernel package
MARKER = Path("ancf_model") / "jit" / "kernels_package.txt"


def kernel_package(kernels: Path) -> str:
    """The top-level name of a copy of the kernel package: ``_ancf_jit_`` + 12 hex digits
    of the sha256 of its ``*.py`` files."""
    sha = hashlib.sha256()
    for path in sorted(kernels.glob("*.py")):
        sha.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return "_ancf_jit_" + sha.hexdigest()[:12]


def ship(project: Path, package: str, element: str = "beam2d") -> tuple:
    """Move the bundled kernels to their top-level package, warm them, ship the cache.

    ``project`` is the staged folder holding the package ``package``; the warm-up runs
    a small model of ``element`` (the beams' loop, or the plates' for a plate element;
    the cache files of the other, if the build user's cache holds them, ship too).  Returns
    ``(folder, path, reason, n_files)``: the kernel package's folder (a project file for
    pythonfmu), the path the warm-up ran (``"numba"`` or ``"numpy"``), why not the
    compiled one, and how many cache files were shipped.
    """
    bundled = project / package / "ancf_model" / "jit" / "kernels"
    name = kernel_package(bundled)
    folder = project / name
    shutil.move(str(bundled), str(folder))
    (project / package / MARKER).write_text(name + "\n", encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(project), "PYTHONDONTWRITEBYTECODE": "1"}
    out = subprocess.run([sys.executable, "-c", WARM, package, element], env=env, cwd=project,
                         capture_output=True, text=True, check=True)
    path, reason, directory = json.loads(out.stdout.strip().splitlines()[-1])
    files = []
    if path == "numba":
        files = sorted(p for p in Path(directory).iterdir() if p.suffix in (".nbi", ".nbc"))
        (folder / "numba_cache").mkdir()
        for src in files:
            shutil.copyfile(src, folder / "numba_cache" / src.name)
    return folder, path, reason, len(files)
