"""The FMU state of an instance (one object), its snapshots, checks and restoration.

Everything the next FMI call of an instance depends on lives in one :class:`FmuState`:
parameters, inputs, start time, the calling-sequence mode and the runtime, whose
integrator holds the integrator state (including the applied forces).
:meth:`FmuState.snapshot` copies it into a ``codec.Snapshot`` (serialized once, as
JSON); :func:`checked` validates a snapshot completely and returns the new
:class:`FmuState`, so a refused state leaves the FMU as it was and an accepted one is
applied by one assignment.  The integrator state is parsed and checked once per
restore (``BeamRuntime.set_state``).  Restoring reuses the runtime when its parameters
are the state's (``GeneralizedAlpha.import_state`` of the parsed values); otherwise the
new runtime builds the model and keeps the parsed integrator state, with no integrator
made until a step or an output needs one (``GeneralizedAlpha.from_parsed``: no initial
accelerations are solved, then or now).  :func:`decoded` checks a deserialized state
against the runtime the slave holds when its parameters are the state's (the model is
not built again for a check).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from . import codec
from .access import step_problem
from .checks import check_parameters

#: calling-sequence modes in which the FMU is initialized
INITIALIZED = ("initialized", "terminated")


@dataclass
class FmuState:
    """The whole state of one FMU instance.

    Attributes
    ----------
    parameters : dict
        FMI parameter name -> value.
    inputs : list of float
        Nodal force inputs ``u`` [N] (:mod:`.layout`), applied at the next doStep.
    start_time : float
        Start time of fmi2SetupExperiment [s].
    mode : str
        ``"instantiated"``, ``"initialization"``, ``"initialized"`` or ``"terminated"``.
    runtime : BeamRuntime or None
        The model and its integrator once initialized, else None.
    """

    parameters: dict
    inputs: list
    start_time: float = 0.0
    mode: str = "instantiated"
    runtime: Optional[Any] = None

    @property
    def initialized(self) -> bool:
        """Whether fmi2ExitInitializationMode has run."""
        return self.mode in INITIALIZED

    def step(self, current_time: float, step_size: float, names, rtol: float,
             units=None):
        """fmi2DoStep of an initialized FMU: None, or why it was refused (unchanged).

        Parameters
        ----------
        current_time, step_size : float
            The master's currentCommunicationPoint and communicationStepSize [s].
        names : sequence of str
            The inputs' names, for messages.
        rtol : float
            Accepted mismatch of ``current_time`` (:func:`.access.step_problem`).
        units : sequence of str, optional
            The inputs' declared units, for messages.
        """
        runtime, inputs = self.runtime, self.inputs
        t_now, t_end = runtime.time, current_time + step_size
        problem = step_problem(t_now, current_time, step_size, names, inputs, rtol, units)
        if problem is not None:
            return problem
        problem = runtime.check_step(t_end, step_size)  # step count, shortest step
        if problem is not None:
            return f"{problem}; the state is unchanged at t = {t_now!r} s"
        ok, message = runtime.advance(t_end, inputs)
        if not ok:
            return (f"the step from t = {t_now!r} s to {t_end!r} s failed ({message}); the "
                    f"state is unchanged at t = {t_now!r} s, retry with a smaller "
                    "communication step")
        return None

    def fingerprint(self) -> tuple:
        """The inputs and the integrator state without counters, as bytes: with the
        doStep arguments, what decides a doStep's outcome."""
        state = None if self.runtime is None else codec.Snapshot(
            {}, {}, {k: v for k, v in self.runtime.get_state().items()
                     if not k.startswith("n_")}).to_bytes()
        return tuple(self.inputs), state

    def snapshot(self, identity: dict) -> codec.Snapshot:
        """The state as a ``codec.Snapshot`` of private copies (fmi2GetFMUstate)."""
        values = {"initialized": self.initialized, "parameters": dict(self.parameters),
                  "inputs": list(self.inputs), "start_time": self.start_time,
                  "hold": None if self.runtime is None else self.runtime.hold_state()}
        integrator = None if self.runtime is None else self.runtime.get_state()
        return codec.Snapshot(dict(identity), values, integrator)


def checked_parameters(specs: list, params: dict) -> dict:
    """The state's parameter values, after type and range checks (ValueError).

    Parameters
    ----------
    specs : list of dict
        The FMU's parameter records (``fmu_src.variables.Variable.to_json``).
    params : dict
        Parameter name -> value, from the state.
    """
    if set(params) != {spec["name"] for spec in specs}:
        raise ValueError("the state's parameters are not this FMU's parameters")
    for spec in specs:
        kind = int if spec["type"] == "Integer" else float
        if type(params[spec["name"]]) is not kind:
            raise ValueError(f"parameter {spec['name']} in the state is not "
                             f"{'an integer' if kind is int else 'a float'}")
    problems = check_parameters(specs, params)
    if problems:
        raise ValueError("; ".join(problems))
    return dict(params)


def _check_slave(snapshot, identity: dict, specs: list, n_inputs: int) -> dict:
    """The snapshot's parameters, after the checks of its slave part (ValueError)."""
    if snapshot.model != identity:
        raise ValueError(f"the state was made by another FMU ({snapshot.model}); this FMU "
                         f"is {identity}")
    slave = snapshot.slave
    params = checked_parameters(specs, slave["parameters"])
    if len(slave["inputs"]) != n_inputs:
        raise ValueError(f"the state has {len(slave['inputs'])} inputs, this FMU "
                         f"{n_inputs}")
    if slave["initialized"] != (snapshot.integrator is not None):
        raise ValueError("the state is inconsistent: initialized without integrator state "
                         "or the other way round")
    return params


def checked(snapshot, current: FmuState, *, identity: dict, specs: list,
            new_runtime) -> FmuState:
    """The :class:`FmuState` a snapshot gives an instance now in ``current``.

    Parameters
    ----------
    snapshot : codec.Snapshot
        The state to apply (not changed; the result holds copies).
    current : FmuState
        The instance's state: its runtime is reused (and only then changed) when its
        parameters are the snapshot's, after every other check passed; its mode
        decides the mode of an uninitialized result.
    identity : dict
        ``model_identifier``, ``element``, ``n_elements`` of this FMU.
    specs : list of dict
        The FMU's parameter records.
    new_runtime : callable
        ``new_runtime(parameters, start_time, state, hold)``: a runtime holding the
        integrator ``state`` and the root ``hold`` (checked there; no integrator is made).

    Raises
    ------
    ValueError
        Saying what is wrong; nothing has been changed then.
    """
    params = _check_slave(snapshot, identity, specs, len(current.inputs))
    values, runtime = snapshot.slave, None
    inputs, start_time = _floats(values)  # before the runtime can change
    if snapshot.integrator is not None:
        runtime = current.runtime
        if runtime is None or runtime.parameters != params:
            runtime = new_runtime(params, values["start_time"], snapshot.integrator,
                                  values["hold"])
        else:
            runtime.set_state(snapshot.integrator, values["start_time"], values["hold"])
    mode = "initialized" if values["initialized"] else \
        "initialization" if current.mode == "initialization" else "instantiated"
    return FmuState(params, inputs, start_time, mode, runtime)


def _floats(values: dict) -> tuple:
    """The inputs and the start time of a snapshot's slave part as floats (ValueError
    for an integer beyond the float range)."""
    try:
        return [float(x) for x in values["inputs"]], float(values["start_time"])
    except OverflowError:
        raise ValueError("the state's inputs must be numbers within the float range "
                         "(|x| < 1.8e308)") from None


def _checked_for(slave, snapshot, current):
    return checked(snapshot, current, identity=slave._identity(), specs=slave._param_specs,
                   new_runtime=lambda p, t, s, h: slave._new_runtime(p, t, state=s, hold=h))


def decoded(slave, size: int, read):
    """The snapshot in ``size`` bytes that ``read()`` returns, after every check.

    The size is checked before the bytes are read; the state is checked as
    fmi2SetFMUstate would apply it, nothing changed: against the runtime the slave
    holds (initialized, or its outputs before) when its parameters are the state's (its
    model is the state's then: ``check_state``), else against a scratch state (a new
    runtime of the state's parameters, without integrator).
    """
    limit = slave.state_limit()
    codec.check_size(size, limit)
    snapshot = codec.decode(read(), limit)
    current = slave._state
    params = _check_slave(snapshot, slave._identity(), slave._param_specs,
                          len(current.inputs))
    values = snapshot.slave
    _floats(values)  # as checked() makes them
    if snapshot.integrator is not None:
        runtime = next((r for r in (current.runtime, slave._preview)
                        if r is not None and r.parameters == params), None)
        if runtime is None:
            slave._new_runtime(params, values["start_time"], state=snapshot.integrator,
                               hold=values["hold"])
        else:
            runtime.check_state(snapshot.integrator, values["start_time"], values["hold"])
    return snapshot


def restore(slave, state) -> None:
    """Apply a snapshot (or ``{"serialized": bytes}``) to the slave, all or nothing."""
    if isinstance(state, dict) and set(state) == {"serialized"}:
        state = codec.decode(state["serialized"], slave.state_limit())
    elif not isinstance(state, codec.Snapshot):
        raise ValueError(f"{type(state).__name__} is not a state of this FMU")
    slave._state, slave._preview = _checked_for(slave, state, slave._state), None
