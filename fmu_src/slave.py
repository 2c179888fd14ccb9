"""pythonfmu slave of the ANCF beam FMU (FMI 2.0 co-simulation): thin FMI glue.

The variables come from ``ancf_fmu.json`` in the FMU's resources (written by
``build_fmu.py`` from ``fmu_src/variables.py``); the physics is the bundled ``ancf_model``
(``GeneralizedAlpha.step_to``), reached through the bundled runtime package.

Written around these properties of pythonfmu 0.7 (see ``fmu_src/README_SECTION.md``):

* The binary imports this file by module name and re-executes it on every instantiation in
  the globals of the first module of that name, then uses that module's class.  The build
  gives every FMU a unique module name, and the module-level code is imports only.
* The bundled runtime and library live in a package with a build-unique name, imported
  explicitly from this instance's resources directory.
* A Python exception becomes fmi2Fatal and pythonfmu drops its text, so every entry point
  logs the reason itself before re-raising (``_guarded``).  Refused steps return False,
  which is fmi2Discard.
* ``_fmu_state_to_bytes`` / ``_fmu_state_from_bytes`` are called on the class, without an
  instance to log through, so deserialization only wraps the bytes; they are parsed and
  checked (and refused with a message) in ``fmi2SetFMUstate``.
"""
import ctypes
import importlib
import importlib.util
import json
import math
import os
import sys
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status


class AncfBeamSlave(Fmi2Slave):
    """ANCF beam as an FMI 2.0 co-simulation slave (see the FMU's documentation)."""

    #: configuration file in the resources directory
    CONFIG_FILE = "ancf_fmu.json"
    CONFIG_FORMAT = "ancf-fmu-config"
    #: accepted mismatch of currentCommunicationPoint, relative to max(|t|, step)
    TIME_RTOL = 1e-9

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        config = self._read_config(self.resources)
        self._config = config
        self.modelName = config["model_identifier"]
        self.description = config["description"]
        self._params = {}
        self._param_specs = []
        self._inputs = []
        self._input_names = []
        self._start_time = 0.0
        self._initialized = False
        self._runtime = None
        self._preview = None
        self._modules = None
        self._pystate = None  # outcome of the pythonfmu work-around, for debugging
        for spec in config["variables"]:
            self._register(spec)
        self._fix_pythonfmu()

    # ----------------------------------------------------------------- set-up helpers
    @classmethod
    def _read_config(cls, resources):
        path = Path(resources) / cls.CONFIG_FILE
        with open(path, encoding="utf-8") as stream:
            config = json.load(stream)
        if config.get("format") != cls.CONFIG_FORMAT:
            raise ValueError(f"{path} is not an ancf-fmu configuration file")
        return config

    def _register(self, spec):
        name, binding = spec["name"], spec["binding"]
        kind, setter = binding["kind"], None
        if kind == "parameter":
            self._params[name] = spec["start"]
            self._param_specs.append(spec)
            getter = lambda n=name: self._params[n]  # noqa: E731
            setter = lambda v, n=name: self._set_parameter(n, v)  # noqa: E731
        elif kind == "constant":
            getter = lambda v=spec["start"]: v  # noqa: E731
        elif kind == "input":
            if binding["index"] != len(self._inputs):
                raise ValueError(f"input {name} is out of order in {self.CONFIG_FILE}")
            self._inputs.append(float(spec["start"]))
            self._input_names.append(name)
            getter = lambda k=binding["index"]: self._inputs[k]  # noqa: E731
            setter = lambda v, k=binding["index"]: self._set_input(k, v)  # noqa: E731
        else:
            getter = lambda j=binding["index"]: self._output(j)  # noqa: E731
        kind_class = Real if spec["type"] == "Real" else Integer
        self.register_variable(kind_class(
            name, causality=Fmi2Causality[spec["causality"]],
            variability=Fmi2Variability[spec["variability"]],
            description=spec["description"], getter=getter, setter=setter))

    def _fix_pythonfmu(self):
        """Work around the pythonfmu 0.7 binary's unload bugs (Linux; a no-op at build
        time, where the binary is not loaded).

        * Its interpreter-guard thread may still be running the library's code when a
          host unloads the library right after a short-lived instance (seen as a
          segfault in that thread after a refused initialization, under load).  The
          library is therefore marked ``RTLD_NODELETE``: it stays mapped until exit.
        * At exit it releases a static ``shared_ptr`` twice (see ``pythonfmu_fix``).
        """
        fix = self._config.get("pystate_fix")
        library = (Path(self.resources).parent / "binaries" / "linux64"
                   / f"{self._config['model_identifier']}.so")
        if fix is None or not sys.platform.startswith("linux") or not library.is_file():
            return
        try:  # pin the already loaded library (RTLD_NOLOAD: never loads a new copy)
            ctypes.CDLL(str(library), mode=os.RTLD_NOW | os.RTLD_NOLOAD | os.RTLD_NODELETE)
        except OSError:
            pass  # not loaded under this path: nothing to pin
        package = self._bundle()
        module = importlib.import_module(f"{package.__name__}.pythonfmu_fix")
        self._pystate = module.balance_pystate(str(library), fix["offset"])

    def _libraries(self):
        """(runtime.beam, runtime.codec, ancf_model) of this FMU's bundle, imported once."""
        if self._modules is None:
            name = self._bundle().__name__
            beam = importlib.import_module(f"{name}.beam")
            codec = importlib.import_module(f"{name}.codec")
            self._modules = (beam, codec, beam.import_library(name))
        return self._modules

    def _bundle(self):
        """The bundle package, imported from this instance's resources directory.

        If an instance of the same FMU (same name, same content) imported it before, that
        module is reused; this directory is added to its search path in case the first
        one's directory was deleted since (hosts extract an FMU per simulation).
        """
        name = self._config["package"]
        path = Path(self.resources) / name
        package = sys.modules.get(name)
        if package is None:
            spec = importlib.util.spec_from_file_location(
                name, path / "__init__.py", submodule_search_locations=[str(path)])
            package = importlib.util.module_from_spec(spec)
            sys.modules[name] = package
            try:
                spec.loader.exec_module(package)
            except BaseException:
                sys.modules.pop(name, None)
                raise
        elif str(path) not in package.__path__:
            package.__path__.append(str(path))
        return package

    def _new_runtime(self, parameters, inputs, start_time):
        beam, _, am = self._libraries()
        return beam.BeamRuntime(am, self._config["element"], self._config["n_elements"],
                                parameters, inputs, start_time)

    def _identity(self):
        return {k: self._config[k] for k in ("model_identifier", "element", "n_elements")}

    def _guarded(self, where, function, *args):
        """Call ``function``; on an exception log it (pythonfmu drops the text), re-raise."""
        try:
            return function(*args)
        except ValueError as exc:
            self.log(f"{where} refused: {exc}", Fmi2Status.error)
            self._outlive_release()
            raise
        except Exception as exc:
            self.log(f"{where} failed: {type(exc).__name__}: {exc}", Fmi2Status.fatal)
            self._outlive_release()
            raise

    def _outlive_release(self):
        """Survive pythonfmu's handling of the exception about to propagate.

        On a Python exception the pythonfmu 0.7 binary releases its references to the
        instance, its log queue and the class, and releases them again in
        fmi2FreeInstance (and the first two in fmi2Reset): without one extra reference
        per extra release the host crashes.  The leak (this instance) happens only after
        an fmi2Fatal.
        """
        try:
            incref = ctypes.pythonapi.Py_IncRef
        except AttributeError:  # libpython not visible to ctypes: nothing we can do
            return
        for obj, extra in ((self, 2), (self.log_queue, 2), (type(self), 1)):
            for _ in range(extra):
                incref(ctypes.py_object(obj))

    # ---------------------------------------------------------------- variable access
    def _set_parameter(self, name, value):
        if self._initialized:
            self.log(f"parameter {name} is fixed after initialization; {value!r} ignored",
                     Fmi2Status.warning)
            return
        self._params[name] = value
        self._preview = None

    def _set_input(self, index, value):
        self._inputs[index] = float(value)
        if not self._initialized:
            self._preview = None

    def _output(self, index):
        runtime = self._runtime if self._initialized else self._preview_runtime()
        return math.nan if runtime is None else runtime.output(index)

    def _preview_runtime(self):
        """Outputs before exitInitializationMode: the initial state for current values."""
        if self._preview is None:
            beam, _, _ = self._libraries()
            if beam.check_parameters(self._param_specs, self._params):
                return None
            self._preview = self._new_runtime(self._params, self._inputs, self._start_time)
        return self._preview

    # ------------------------------------------------------------------ FMI functions
    def get_real(self, vrs):
        return self._guarded("fmi2GetReal", super().get_real, vrs)

    def get_integer(self, vrs):
        return self._guarded("fmi2GetInteger", super().get_integer, vrs)

    def get_boolean(self, vrs):
        return self._guarded("fmi2GetBoolean", super().get_boolean, vrs)

    def get_string(self, vrs):
        return self._guarded("fmi2GetString", super().get_string, vrs)

    def set_real(self, vrs, values):
        self._guarded("fmi2SetReal", super().set_real, vrs, values)

    def set_integer(self, vrs, values):
        self._guarded("fmi2SetInteger", super().set_integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._guarded("fmi2SetBoolean", super().set_boolean, vrs, values)

    def set_string(self, vrs, values):
        self._guarded("fmi2SetString", super().set_string, vrs, values)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)
        self._preview = None

    def exit_initialization_mode(self):
        self._guarded("exitInitializationMode", self._initialize)

    def _initialize(self):
        beam, _, _ = self._libraries()
        problems = beam.check_parameters(self._param_specs, self._params)
        if problems:
            raise ValueError("; ".join(problems))
        self._runtime = self._new_runtime(self._params, self._inputs, self._start_time)
        self._initialized = True
        self._preview = None

    def do_step(self, current_time, step_size):
        return self._guarded("doStep", self._step, current_time, step_size)

    def _refuse(self, message):
        self.log(f"doStep refused: {message}", Fmi2Status.discard)
        return False

    def _step(self, current_time, step_size):
        if not self._initialized:
            return self._refuse("the FMU is not initialized (call "
                                "fmi2ExitInitializationMode first)")
        t_now = self._runtime.time
        if not (math.isfinite(step_size) and step_size > 0.0):
            return self._refuse(f"communicationStepSize = {step_size!r} s; it must be > 0")
        tolerance = self.TIME_RTOL * max(abs(t_now), step_size)
        if not (abs(current_time - t_now) <= tolerance):
            return self._refuse(
                f"currentCommunicationPoint = {current_time!r} s is not the FMU's current "
                f"time {t_now!r} s (use fmi2SetFMUstate to go back)")
        t_end = current_time + step_size
        if not t_end > t_now:
            return self._refuse(f"the step ends at {t_end!r} s, not after {t_now!r} s")
        for name, value in zip(self._input_names, self._inputs):
            if not math.isfinite(value):
                return self._refuse(f"input {name} = {value!r} N is not finite; the state "
                                    "is unchanged, set a finite value and step again")
        ok, message = self._runtime.advance(t_end, self._inputs)
        if not ok:
            return self._refuse(f"the step from t = {t_now!r} s to {t_end!r} s failed "
                                f"({message}); the state is unchanged at t = {t_now!r} s, "
                                "retry with a smaller communication step")
        return True

    # -------------------------------------------------------------------- FMU state
    def _get_fmu_state(self):
        return self._guarded("fmi2GetFMUstate", self._snapshot)

    def _snapshot(self):
        _, codec, _ = self._libraries()
        integrator, applied = (None, None) if self._runtime is None \
            else self._runtime.get_state()
        slave = {"initialized": self._initialized, "parameters": dict(self._params),
                 "inputs": list(self._inputs), "applied": applied,
                 "start_time": self._start_time}
        return codec.Snapshot(self._identity(), slave, integrator)

    def _set_fmu_state(self, state):
        self._guarded("fmi2SetFMUstate", self._restore, state)

    def _restore(self, state):
        beam, codec, _ = self._libraries()
        if isinstance(state, dict) and set(state) == {"serialized"}:
            snapshot = codec.decode(state["serialized"])
        elif isinstance(state, codec.Snapshot):
            snapshot = state.copy()
        else:
            raise ValueError(f"{type(state).__name__} is not a state of this FMU")
        if snapshot.model != self._identity():
            raise ValueError(f"the state was made by another FMU ({snapshot.model}); "
                             f"this FMU is {self._identity()}")
        slave = snapshot.slave
        params = self._checked_parameters(beam, slave["parameters"])
        if len(slave["inputs"]) != len(self._inputs):
            raise ValueError(f"the state has {len(slave['inputs'])} inputs, this FMU "
                             f"{len(self._inputs)}")
        if slave["initialized"] != (snapshot.integrator is not None):
            raise ValueError("the state is inconsistent: initialized without integrator "
                             "state or the other way round")
        runtime = None
        if snapshot.integrator is not None:
            if slave["applied"] is None:
                raise ValueError("the state has an integrator state but no applied forces")
            runtime = self._runtime
            if runtime is None or runtime.parameters != params:
                runtime = self._new_runtime(params, slave["applied"], slave["start_time"])
            runtime.set_state(snapshot.integrator, slave["applied"])
        self._params = params
        self._inputs = [float(x) for x in slave["inputs"]]
        self._start_time = float(slave["start_time"])
        self._initialized = slave["initialized"]
        self._runtime = runtime
        self._preview = None

    def _checked_parameters(self, beam, params):
        if set(params) != set(self._params):
            raise ValueError("the state's parameters are not this FMU's parameters")
        for spec in self._param_specs:
            if spec["type"] == "Integer" and type(params[spec["name"]]) is not int:
                raise ValueError(f"parameter {spec['name']} in the state is not an integer")
        problems = beam.check_parameters(self._param_specs, params)
        if problems:
            raise ValueError("; ".join(problems))
        return dict(params)

    @staticmethod
    def _fmu_state_to_bytes(state):
        if isinstance(state, dict) and set(state) == {"serialized"}:
            return bytes(state["serialized"])
        return state.to_bytes()

    @staticmethod
    def _fmu_state_from_bytes(state):
        # Only wrap: parsed and checked by fmi2SetFMUstate, which can log the reason.
        return {"serialized": bytes(state)}
