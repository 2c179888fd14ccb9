"""Held inputs: the FMU runtime sets new loads only when its inputs change (in-process).

A master that holds its inputs over communication steps (the common case) makes the
runtime skip ``GeneralizedAlpha.set_loads``: the loads held are already those of the
inputs.  The reference is the runtime that sets them at every step, as a restore forces
it to (the state's loads replace the held ones); both must continue bit for bit alike,
and a restored state's loads must act even when the inputs equal those held before.
"""
import numpy as np

import ancf_model as am
from fmu_src.runtime import beam, checks, layout
from fmu_src.variables import model_config, variables

ELEMENT, N_ELEMENTS = "beam2d", 2
N_INPUTS = layout.input_size(2, N_ELEMENTS + 1, carried=False)
TIP_Y = N_INPUTS - 1  # the last input: tip.F_y [N] (fmu_src/runtime/layout.py)


def _runtime():
    specs = [v.to_json() for v in variables(model_config(ELEMENT, N_ELEMENTS))
             if v.causality == "parameter"]
    params = {s["name"]: s["start"] for s in specs}
    assert checks.check_parameters(specs, params) == []
    return beam.BeamRuntime(am, model_config(ELEMENT, N_ELEMENTS), params, [0.0] * N_INPUTS)


def _inputs(tip_y):
    u = [0.0] * N_INPUTS
    u[TIP_Y] = tip_y
    return u


def _counted(runtime):
    """Count the integrator's ``set_loads`` calls (the attribute shadows the method)."""
    integ, calls = runtime.integrator, []
    original = integ.set_loads

    def set_loads(**loads):
        calls.append(loads)
        original(**loads)
    integ.set_loads = set_loads
    return calls


def _same(a, b):
    """Two ``get_state`` dicts equal bit for bit (arrays by their bytes)."""
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], np.ndarray):
            assert a[key].tobytes() == b[key].tobytes(), key
        else:
            assert a[key] == b[key], key


def test_held_inputs_set_no_loads_and_change_nothing():
    held, reference = _runtime(), _runtime()
    calls = _counted(held)
    schedule = [-0.5] * 6 + [0.25] * 6  # a tip load [N], held, then changed and held
    for k, tip_y in enumerate(schedule, start=1):
        u = _inputs(tip_y)
        assert held.advance(k * 1e-3, u)[0]
        reference.set_state(reference.get_state())  # restored: new loads at every step
        assert reference.advance(k * 1e-3, u)[0]
        _same(held.get_state(), reference.get_state())
    assert len(calls) == 2  # the first step and the change; none while held
    assert held.get_state()["forces"][-1] == 0.25  # tip.F_y (flattened: the last entry)


def test_a_restored_state_brings_its_loads():
    """After a restore the held-input shortcut must not keep the loads held before it."""
    rt = _runtime()
    for k in range(1, 4):
        assert rt.advance(k * 1e-3, _inputs(-0.5))[0]
    saved = rt.get_state()  # holds tip.F_y = -0.5 N
    assert rt.advance(4e-3, _inputs(0.25))[0]
    rt.set_state(saved)
    calls = _counted(rt)
    assert rt.advance(4e-3, _inputs(0.25))[0]  # the inputs equal those held before
    fresh = _runtime()
    fresh.set_state(saved)
    assert fresh.advance(4e-3, _inputs(0.25))[0]
    assert len(calls) == 1
    _same(rt.get_state(), fresh.get_state())
