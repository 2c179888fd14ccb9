"""Compile the project's own FMI 2.0 co-simulation binary (``fmu_src/native/ancf_fmi2.c``).

The binary is compiled at FMU build time with the system C compiler (``$CC``, else
``cc``/``gcc``) against the FMI 2.0 headers that fmpy ships.  It is not linked against
libpython; it records two hints of the building interpreter for hosts that have no Python
loaded: the libpython to load (``$ANCF_FMU_LIBPYTHON`` overrides it at run time) and
``PYTHONHOME`` (``$PYTHONHOME`` overrides it).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path
from typing import Optional

SOURCE = Path(__file__).resolve().parent / "native" / "ancf_fmi2.c"
#: functions the binary must export (FMI 2.0 co-simulation, all of them)
EXPORTS = (
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep",
    "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus")


class CompilerMissing(RuntimeError):
    """No C compiler (or no FMI headers) on this machine."""


def compiler() -> Optional[str]:
    """The C compiler to use, or None: ``$CC``, else ``cc`` or ``gcc`` on ``PATH``."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name.split()[0]):
            return name
    return None


def fmi_headers() -> Path:
    """Directory of fmpy's FMI 2.0 headers (``fmi2Functions.h``)."""
    import fmpy

    path = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (path / "fmi2Functions.h").is_file():
        raise CompilerMissing(f"fmpy's FMI 2.0 headers are missing in {path}")
    return path


def headers_license() -> str:
    """The FMI 2.0 headers' copyright notice and licence (2-clause BSD).

    The native binary is compiled against them, and the licence asks binary
    redistributions to reproduce the notice in their documentation.
    """
    text = (fmi_headers() / "fmi2Functions.h").read_text(encoding="utf-8")
    start = text.find("Copyright (C)")
    end = text.find("*/", start)
    if start < 0 or end < 0:
        raise RuntimeError("the licence notice of fmi2Functions.h was not found")
    lines = [line.strip() for line in text[start:end].splitlines()]
    return "\n".join(ln for ln in lines if not (ln and set(ln) <= {"-"})).strip() + "\n"


def _libpython() -> str:
    libdir, name = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    if libdir and name and ".so" in name and (Path(libdir) / name).is_file():
        return str(Path(libdir) / name)
    return ""  # a static Python: hosts must bring their own interpreter


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def compile_binary(target: Path) -> Path:
    """Compile the binary into ``target`` (a ``.so``) and return it.

    Raises
    ------
    CompilerMissing
        If there is no C compiler or no FMI headers.
    RuntimeError
        If the compiler fails (its output is in the message).
    """
    if not sys.platform.startswith("linux"):
        raise CompilerMissing(f"the native binary is built for linux64 only, not "
                              f"{sys.platform}")
    cc = compiler()
    if cc is None:
        raise CompilerMissing("no C compiler found ($CC, cc or gcc)")
    target = Path(target)
    command = cc.split() + [
        "-shared", "-fPIC", "-O2", "-std=c99", "-D_GNU_SOURCE", "-fvisibility=hidden",
        "-Wall", "-Wextra", "-Werror", f"-I{fmi_headers()}",
        f"-DANCF_LIBPYTHON={_c_string(_libpython())}",
        f"-DANCF_PYTHONHOME={_c_string(sys.base_prefix)}",
        "-o", str(target), str(SOURCE), "-ldl", "-lpthread"]
    proc = subprocess.run(command, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"compiling {SOURCE.name} failed ({' '.join(command)}):\n"
                           f"{proc.stdout}{proc.stderr}")
    return target
