"""What a host may ask: variable access by value reference and doStep arguments, each
refused with a message that names the variable or argument and why."""
from __future__ import annotations

import math


def variables(table: dict, vrs, kind: str, setting: bool, model: str) -> list:
    """The pythonfmu variables ``table[vr]`` for ``vrs``, all of type ``kind``.

    Parameters
    ----------
    table : dict
        Value reference -> pythonfmu ``ScalarVariable`` (the slave's ``vars``).
    vrs : sequence of int
        Value references asked for.
    kind : {"Real", "Integer", "Boolean", "String"}
        The type of the fmi2Get/fmi2Set function called.
    setting : bool
        True for fmi2Set* (outputs and constants are refused).
    model : str
        Model identifier, for the message.

    Raises
    ------
    ValueError
        Naming the first value reference that does not exist, has another type or
        cannot be set, and why.
    """
    found = []
    for vr in vrs:
        var = table.get(vr) if type(vr) is int else None
        if var is None:
            raise ValueError(f"value reference {vr!r} is not a variable of {model} "
                             f"(0 to {len(table) - 1})")
        actual = type(var).__name__
        if actual != kind:
            verb = "Set" if setting else "Get"
            raise ValueError(f"{var.name} (value reference {vr}) is of type {actual}, not "
                             f"{kind}: use fmi2{verb}{actual}")
        if setting and var.setter is None:
            what = "a constant" if var.variability.name == "constant" else "an output"
            raise ValueError(f"{var.name} (value reference {vr}) is {what}: it cannot be "
                             "set")
        found.append(var)
    return found


def step_problem(t_now: float, current_time: float, step_size: float, names, values,
                 rtol: float, units=None):
    """Why fmi2DoStep(current_time, step_size) cannot run from ``t_now``, or None.

    Parameters
    ----------
    t_now : float
        The FMU's time [s].
    current_time, step_size : float
        The master's currentCommunicationPoint and communicationStepSize [s].
    names, values : sequence of str, sequence of float
        The inputs' names and values (in their ``units``); every value must be finite.
    rtol : float
        Accepted mismatch of ``current_time``, relative to ``max(|t_now|, step_size)``.
    units : sequence of str, optional
        The inputs' declared units (the modelDescription's, ``"1"`` dimensionless), for
        the message; None: none shown.
    """
    if not (math.isfinite(step_size) and step_size > 0.0):
        return f"communicationStepSize = {step_size!r} s; it must be > 0"
    if not abs(current_time - t_now) <= rtol * max(abs(t_now), step_size):
        return (f"currentCommunicationPoint = {current_time!r} s is not the FMU's current "
                f"time {t_now!r} s (use fmi2SetFMUstate to go back)")
    if not current_time + step_size > t_now:
        return f"the step ends at {current_time + step_size!r} s, not after {t_now!r} s"
    if math.isfinite(sum(values)):  # all finite (a sum of finite ones may overflow)
        return None
    for k, (name, value) in enumerate(zip(names, values)):
        if not math.isfinite(value):
            unit = "" if units is None or units[k] in (None, "1") else f" {units[k]}"
            return (f"input {name} = {value!r}{unit} is not finite; the state is "
                    "unchanged, set a finite value and step again")
    return None
