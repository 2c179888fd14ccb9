"""Python side of the native FMI 2.0 binary (``fmu_src/native/ancf_fmi2.c``).

The binary calls one method of an :class:`Instance` per ``fmi2`` function, with C buffers
passed as integer addresses, and returns the integer FMI status the method returns.  The
methods never raise: a refused call is ``fmi2Discard`` or ``fmi2Error`` with a message.
This layer owns what the FMI standard asks of an FMU as a whole and PythonFMU 0.7's
binary gets wrong:

* messages: warnings, discards, errors and fatals always reach the host's logger, debug
  and info messages only with ``loggingOn`` (and the categories of
  ``fmi2SetDebugLogging``);
* statuses: ``fmi2Error`` where a call is refused (bad variable access, a refused
  parameter set or state), never ``fmi2Fatal`` for a Python exception;
* ``fmi2GetBooleanStatus(fmi2Terminated)`` is false after a Discard (the FMU can go on
  with a smaller step or other inputs) unless the master repeated the very request that
  was refused (see the slave's ``terminated``), and
  ``fmi2GetRealStatus(fmi2LastSuccessfulTime)`` is the FMU's own time;
* FMU states are integer handles into a per-instance table, so a host can hold, set and
  free them in any order, and no raw Python object pointer crosses the C boundary;
* nothing accumulates per instantiation: the slave module is imported once per process
  (its name is build-unique) and ``sys.path`` is restored after that import.

No physics: the slave (``fmu_src/slave.py``) maps variables to the runtime.
"""
from __future__ import annotations

import ctypes
import functools
import importlib.util
import itertools
import re
import sys
import traceback
import types
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p,
                           ctypes.c_char_p)
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int,
            "String": ctypes.c_void_p}
#: fmi2StatusKind values
_DO_STEP_STATUS, _PENDING_STATUS, _LAST_SUCCESSFUL_TIME, _TERMINATED = 0, 1, 2, 3
#: most value references one fmi2Get/fmi2Set call may pass
MAX_NVR = 1 << 24
_GUID = re.compile(rb'<fmiModelDescription\b[^>]*?\bguid="([^"]*)"', re.DOTALL)


def _process_shared(name: str, default):
    """A value shared by every FMU bridge in this process (created on first use)."""
    module = sys.modules.setdefault("_ancf_fmu_boot", types.ModuleType("_ancf_fmu_boot"))
    return module.__dict__.setdefault(name, default)


def _text(exc: BaseException) -> str:
    return "".join(traceback.format_exception_only(type(exc), exc)).strip()


def _entry(where: str):
    """Decorate a bridge method: an exception it did not foresee is fmi2Error with the
    exception's text (the binary would only know that something failed)."""
    def wrap(method):
        @functools.wraps(method)
        def call(self, *args):
            try:
                return method(self, *args)
            except Exception as exc:  # noqa: BLE001 - every failure is a status
                return self._refuse(where, f"failed: {_text(exc)}")
        return call
    return wrap


def _check_guid(resources: Path, guid: str) -> None:
    """Refuse a GUID that is not the modelDescription's (if the host extracted it)."""
    try:
        head = (resources.parent / "modelDescription.xml").read_bytes()[:4096]
    except OSError:
        return  # the host keeps the modelDescription elsewhere: nothing to compare
    found = _GUID.search(head)
    if found and found.group(1).decode("utf-8", "replace") != guid:
        raise ValueError(f"fmuGUID {guid!r} is not this FMU's GUID "
                         f"{found.group(1).decode('utf-8', 'replace')!r} "
                         "(modelDescription.xml)")


def _slave_class(resources: Path, config: dict):
    """The slave class of this FMU, its module imported once per process.

    The module name is build-unique (``ancf_beam_<digest>``), so a module of that name
    already imported is this very code.  ``sys.path`` gets the resources directory only
    while the module imports (for the bundled ``pythonfmu`` if the host has none).
    """
    name = config["slave_module"]
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, resources / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        path_before = list(sys.path)
        sys.path.insert(0, str(resources))
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
        finally:
            sys.path[:] = path_before
    return getattr(module, config["slave_class"])


class Instance:
    """One FMU instance as seen by the native binary.

    Parameters
    ----------
    resources : Path
        The FMU's extracted ``resources`` directory.
    config : dict
        ``resources/ancf_fmu.json``.
    guid : str
        ``fmuGUID`` of fmi2Instantiate (checked against modelDescription.xml).
    name : str
        Instance name.
    visible, logging_on : int
        ``fmi2Instantiate`` flags.
    log_address : int
        Address of ``ancf_log(component, status, category, message)`` in the binary.
    component : int
        The binary's component pointer, passed back to ``ancf_log``.
    """

    def __init__(self, resources: Path, config: dict, guid: str, name: str, visible: int,
                 logging_on: int, log_address: int, component: int):
        _check_guid(resources, guid)
        self._logger = _LOGGER(log_address)
        self._component = component
        self._args = {"instance_name": name, "resources": str(resources),
                      "visible": bool(visible), "ancf_native": True}
        self._logging_on = bool(logging_on)
        self._categories = None  # None: all categories
        self._states, self._serialized = {}, {}
        self._strings = []  # keeps the buffers of the last fmi2GetString alive
        self._class = _slave_class(resources, config)
        self.slave = None
        self.slave = self._class(**self._args)
        self._flush()

    # --------------------------------------------------------------------- logging
    def _emit(self, status: int, category: str, message: str) -> None:
        if status >= WARNING or (self._logging_on and (
                self._categories is None or category in self._categories)):
            self._logger(self._component, status, category.encode("utf-8"),
                         message.encode("utf-8", "replace"))

    def _flush(self) -> None:
        if self.slave is None:
            return
        queue = self.slave.log_queue
        while queue:
            msg = queue.pop(0)
            self._emit(int(msg.status), str(msg.category), str(msg.msg))

    def _result(self, where: str, function, *args) -> tuple:
        """``(status, value)`` of ``function(*args)``: OK, DISCARD if it returns False,
        ERROR (value None) if it raises; the slave's messages are forwarded."""
        queued = len(self.slave.log_queue) if self.slave is not None else 0
        try:
            value = function(*args)
            status = DISCARD if value is False else OK
        except Exception as exc:  # noqa: BLE001 - every failure is a status
            status, value = ERROR, None
            if self.slave is None or len(self.slave.log_queue) <= queued:
                self._emit(ERROR, "logStatusError", f"{where} failed: {_text(exc)}")
        self._flush()
        return status, value

    def _call(self, where: str, function, *args) -> int:
        """The status of :meth:`_result`."""
        return self._result(where, function, *args)[0]

    def _refuse(self, where: str, message: str, status: int = ERROR) -> int:
        category = "logStatusError" if status == ERROR else "logStatusDiscard"
        self._emit(status, category, f"{where}: {message}")
        return status

    # ------------------------------------------------------------ life cycle calls
    def free(self) -> int:
        """fmi2FreeInstance: drop the slave and every state."""
        self.slave, self._states, self._serialized = None, {}, {}
        return OK

    def reset(self) -> int:
        """fmi2Reset: a fresh slave (defaults, not initialized); states stay valid."""
        def renew():
            self.slave = self._class(**self._args)
        return self._call("fmi2Reset", renew)

    @_entry("fmi2SetDebugLogging")
    def set_debug_logging(self, on: int, count: int, address: int) -> int:
        """fmi2SetDebugLogging with ``count`` category names at ``address``."""
        if count and not address:
            return self._refuse("fmi2SetDebugLogging", f"nCategories = {count} but "
                                "categories is NULL")
        if count > len(self.slave.log_categories):
            return self._refuse("fmi2SetDebugLogging", f"nCategories = {count}, but this "
                                f"FMU has {len(self.slave.log_categories)} categories")
        raw = list((ctypes.c_char_p * count).from_address(address)) if count else []
        if None in raw:
            return self._refuse("fmi2SetDebugLogging",
                                f"categories[{raw.index(None)}] is NULL")
        names = [p.decode("utf-8", "replace") for p in raw]
        unknown = [n for n in names if n not in self.slave.log_categories]
        if unknown:
            return self._refuse("fmi2SetDebugLogging", f"unknown log categories {unknown}; "
                                f"this FMU has {sorted(self.slave.log_categories)}")
        self._logging_on = bool(on)
        self._categories = set(names) if names and "logAll" not in names else None
        return OK

    def setup_experiment(self, tol_defined, tolerance, start, stop_defined, stop) -> int:
        """fmi2SetupExperiment."""
        return self._call("fmi2SetupExperiment", self.slave.setup_experiment, start,
                          stop if stop_defined else None,
                          tolerance if tol_defined else None)

    def enter_initialization_mode(self) -> int:
        """fmi2EnterInitializationMode."""
        return self._call("fmi2EnterInitializationMode",
                          self.slave.enter_initialization_mode)

    def exit_initialization_mode(self) -> int:
        """fmi2ExitInitializationMode."""
        return self._call("fmi2ExitInitializationMode", self.slave.exit_initialization_mode)

    def terminate(self) -> int:
        """fmi2Terminate."""
        return self._call("fmi2Terminate", self.slave.terminate)

    def do_step(self, t: float, dt: float, no_set_prior: int) -> int:
        """fmi2DoStep: False from the slave is fmi2Discard."""
        return self._call("fmi2DoStep", self.slave.do_step, t, dt)

    def unsupported(self, function: str) -> int:
        """A function whose capability the modelDescription does not declare."""
        return self._refuse(function, "not supported by this FMU (see its "
                                      "modelDescription.xml capability flags)")

    # ------------------------------------------------------------ variable access
    def _value_references(self, where: str, vr_address: int, count: int, address: int):
        """``(None, vrs)``, or ``(status, None)`` for NULL buffers or an absurd count."""
        if count and not (vr_address and address):
            return self._refuse(where, "vr or value is NULL"), None
        if count > MAX_NVR:
            return self._refuse(where, f"nvr = {count} is more than {MAX_NVR}"), None
        return None, list((ctypes.c_uint * count).from_address(vr_address)) if count else []

    @_entry("fmi2Get")
    def get(self, kind: str, vr_address: int, count: int, address: int) -> int:
        """fmi2Get<kind> of ``count`` values."""
        where = f"fmi2Get{kind}"
        refused, vrs = self._value_references(where, vr_address, count, address)
        if refused is not None:
            return refused
        status, values = self._result(where, getattr(self.slave, f"get_{kind.lower()}"), vrs)
        if status != OK:
            return status
        out = (_C_TYPES[kind] * count).from_address(address) if count else []
        if kind == "String":
            self._strings = [ctypes.c_char_p(str(v).encode("utf-8")) for v in values]
            values = [ctypes.cast(s, ctypes.c_void_p).value for s in self._strings]
        for i, value in enumerate(values):
            out[i] = value
        return OK

    @_entry("fmi2Set")
    def set(self, kind: str, vr_address: int, count: int, address: int) -> int:
        """fmi2Set<kind> of ``count`` values."""
        where = f"fmi2Set{kind}"
        refused, vrs = self._value_references(where, vr_address, count, address)
        if refused is not None:
            return refused
        values = list((_C_TYPES[kind] * count).from_address(address)) if count else []
        if kind == "Boolean":
            values = [bool(v) for v in values]
        elif kind == "String":
            values = [ctypes.string_at(v).decode("utf-8") if v else "" for v in values]
        return self._call(where, getattr(self.slave, f"set_{kind.lower()}"), vrs, values)

    @_entry("fmi2Get*Status")
    def status(self, where: str, kind: str, which: int, address: int) -> int:
        """``where`` (fmi2Get*Status) for a value of C type ``kind``.

        The FMU is synchronous (no fmi2Pending).
        """
        if not address:
            return self._refuse(where, "value is NULL")
        if kind == "fmi2Real" and which == _LAST_SUCCESSFUL_TIME:
            ctypes.c_double.from_address(address).value = self.slave.current_time()
            return OK
        if kind == "fmi2Boolean" and which == _TERMINATED:
            ctypes.c_int.from_address(address).value = int(self.slave.terminated())
            return OK
        return self._refuse(where, f"status kind {which} is not available: fmi2DoStep "
                                   "never returns fmi2Pending", DISCARD)

    # ------------------------------------------------------------------ FMU states
    @_entry("fmi2GetFMUstate")
    def get_state(self, address: int) -> int:
        """fmi2GetFMUstate: a snapshot under a new (or the given) handle."""
        if not address:
            return self._refuse("fmi2GetFMUstate", "FMUstate is NULL")
        slot = ctypes.c_void_p.from_address(address)
        status, snapshot = self._result("fmi2GetFMUstate", self.slave._get_fmu_state)
        if status != OK:
            return status
        handle = slot.value if slot.value in self._states else self._new_handle()
        self._states[handle] = snapshot
        self._serialized.pop(handle, None)
        slot.value = handle
        return OK

    @staticmethod
    def _new_handle() -> int:
        """A state handle unique in the process, so that another instance's is refused."""
        return next(_process_shared("state_handles", itertools.count(1)))

    def _state(self, where: str, handle: int):
        state = self._states.get(handle)
        if state is None:
            self._refuse(where, "unknown FMU state (freed, or made by another instance)")
        return state

    @_entry("fmi2SetFMUstate")
    def set_state(self, handle: int) -> int:
        """fmi2SetFMUstate."""
        state = self._state("fmi2SetFMUstate", handle)
        if state is None:
            return ERROR
        return self._call("fmi2SetFMUstate", self.slave._set_fmu_state, state)

    @_entry("fmi2FreeFMUstate")
    def free_state(self, address: int) -> int:
        """fmi2FreeFMUstate: forget the handle and set it to NULL."""
        if not address:
            return self._refuse("fmi2FreeFMUstate", "FMUstate is NULL")
        slot = ctypes.c_void_p.from_address(address)
        if slot.value:
            self._states.pop(slot.value, None)
            self._serialized.pop(slot.value, None)
            slot.value = None
        return OK

    def _bytes(self, where: str, handle: int):
        if handle not in self._serialized:
            state = self._state(where, handle)
            if state is None:
                return None
            status, data = self._result(where, self.slave._fmu_state_to_bytes, state)
            if status != OK:
                return None
            self._serialized[handle] = bytes(data)
        return self._serialized[handle]

    @_entry("fmi2SerializedFMUstateSize")
    def serialized_size(self, handle: int, address: int) -> int:
        """fmi2SerializedFMUstateSize."""
        if not address:
            return self._refuse("fmi2SerializedFMUstateSize", "size is NULL")
        data = self._bytes("fmi2SerializedFMUstateSize", handle)
        if data is None:
            return ERROR
        ctypes.c_size_t.from_address(address).value = len(data)
        return OK

    @_entry("fmi2SerializeFMUstate")
    def serialize(self, handle: int, address: int, size: int) -> int:
        """fmi2SerializeFMUstate into ``size`` bytes at ``address``."""
        if not address:
            return self._refuse("fmi2SerializeFMUstate", "serializedState is NULL")
        data = self._bytes("fmi2SerializeFMUstate", handle)
        if data is None:
            return ERROR
        if size < len(data):
            return self._refuse("fmi2SerializeFMUstate", f"the buffer has {size} bytes, "
                                f"the state needs {len(data)}")
        ctypes.memmove(address, data, len(data))
        return OK

    @_entry("fmi2DeSerializeFMUstate")
    def deserialize(self, address: int, size: int, state_address: int) -> int:
        """fmi2DeSerializeFMUstate: the bytes are checked here (refused: fmi2Error)."""
        where = "fmi2DeSerializeFMUstate"
        if not state_address or (size and not address):
            return self._refuse(where, "serializedState or FMUstate is NULL")
        status, state = self._result(where, self.slave.decode_state, size,
                                     lambda: ctypes.string_at(address, size) if size else b"")
        if status != OK:
            return status
        handle = self._new_handle()
        self._states[handle] = state
        ctypes.c_void_p.from_address(state_address).value = handle
        return OK
