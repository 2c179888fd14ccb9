"""FMU state snapshots of the slave, their checks and their restoration (FMI glue).

A snapshot (``codec.Snapshot``) carries the slave's variables (parameters, inputs,
start time, initialized flag) and the integrator state.  :func:`checked` validates all of
it before anything is applied, so a refused state leaves the FMU as it was.
:func:`snapshot`, :func:`restore` and :func:`decoded` take the slave
(``fmu_src/slave.py``) whose state they read or write.
"""
from __future__ import annotations

from .beam import check_parameters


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


def checked(snapshot, *, identity: dict, specs: list, n_inputs: int, runtime,
            new_runtime) -> tuple:
    """``(parameters, runtime holding the state)`` of a snapshot, after every check.

    Parameters
    ----------
    snapshot : codec.Snapshot
        The state to apply.
    identity : dict
        ``model_identifier``, ``element``, ``n_elements`` of this FMU.
    specs : list of dict
        The FMU's parameter records.
    n_inputs : int
        Number of inputs of this FMU.
    runtime : BeamRuntime or None
        The current runtime: reused (and only then changed) when its parameters are
        the state's, after the state passed every check.
    new_runtime : callable
        ``new_runtime(parameters, inputs, start_time)`` builds a runtime.

    Raises
    ------
    ValueError
        Saying what is wrong; nothing has been changed then.
    """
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
    if snapshot.integrator is None:
        return params, None
    if slave["applied"] is None:
        raise ValueError("the state has an integrator state but no applied forces")
    if runtime is None or runtime.parameters != params:
        runtime = new_runtime(params, slave["applied"], slave["start_time"])
    runtime.set_state(snapshot.integrator, slave["applied"], slave["start_time"])
    return params, runtime


def snapshot(slave):
    """The slave's complete state as a ``codec.Snapshot`` (private copies)."""
    _, codec, _ = slave._libraries()
    integrator, applied = (None, None) if slave._runtime is None \
        else slave._runtime.get_state()
    values = {"initialized": slave._initialized, "parameters": dict(slave._params),
              "inputs": list(slave._inputs), "applied": applied,
              "start_time": slave._start_time}
    return codec.Snapshot(slave._identity(), values, integrator)


def _checked_for(slave, state, runtime):
    return checked(state, identity=slave._identity(), specs=slave._param_specs,
                   n_inputs=len(slave._inputs), runtime=runtime,
                   new_runtime=slave._new_runtime)


def decoded(slave, size: int, read):
    """The snapshot in ``size`` bytes that ``read()`` returns, after every check.

    The size is checked before the bytes are read; the state is checked on a scratch
    runtime, so the slave is untouched.
    """
    codec = slave._libraries()[1]
    codec.check_size(size, slave.state_limit())
    state = codec.decode(read(), slave.state_limit())
    _checked_for(slave, state, None)
    return state


def restore(slave, state) -> None:
    """Apply a snapshot (or ``{"serialized": bytes}``) to the slave, all or nothing."""
    codec = slave._libraries()[1]
    if isinstance(state, dict) and set(state) == {"serialized"}:
        state = codec.decode(state["serialized"], slave.state_limit())
    elif isinstance(state, codec.Snapshot):
        state = state.copy()
    else:
        raise ValueError(f"{type(state).__name__} is not a state of this FMU")
    params, runtime = _checked_for(slave, state, slave._runtime)
    values = state.slave
    slave._params = params
    slave._inputs = [float(x) for x in values["inputs"]]
    slave._start_time = float(values["start_time"])
    slave._runtime, slave._preview = runtime, None
    if values["initialized"]:
        slave._mode = "initialized"
    elif slave._mode != "initialization":
        slave._mode = "instantiated"
