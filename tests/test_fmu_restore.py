"""Restoring an FMU state (in-process, no FMU build): one state object, serialized once,
restored without solving initial accelerations.

The state of an instance is one ``states.FmuState``; its snapshot holds the applied
forces once (in the integrator state, as ``GeneralizedAlpha.get_state`` writes them).
Restoring reuses the instance's runtime when its parameters are the state's
(``GeneralizedAlpha.import_state`` of the state parsed once); otherwise it builds only the
model and keeps the checked integrator state: no ``GeneralizedAlpha`` is made until a step
or an output needs the integrator, and then ``GeneralizedAlpha.from_parsed`` solves no
initial accelerations.
"""
import json

import numpy as np
import pytest

import ancf_model as am
from fmu_src.runtime import beam, codec, layout, states
from fmu_src.variables import model_config, parameters

CONFIG = model_config("beam2d", 2)
IDENTITY = {"model_identifier": "AncfBeam2D", "element": "beam2d", "n_elements": 2}
N_INPUTS = layout.input_size(2, 3, carried=False)  # 3 nodes in 2D, tip force
SPECS = [v.to_json() for v in parameters(CONFIG)]
DEFAULTS = {s["name"]: s["start"] for s in SPECS}
FORCES = [0.0] * 5 + [-0.5]  # the nodal forces: on the tip node
LOAD = FORCES + [0.0, 0.0]  # and no tip.F_*


@pytest.fixture()
def solves(monkeypatch):
    """Counts the integrator's initial-acceleration solves (constructions)."""
    calls = []
    original = am.GeneralizedAlpha._initial_acceleration

    def counted(self, *args):
        calls.append(1)
        return original(self, *args)

    monkeypatch.setattr(am.GeneralizedAlpha, "_initial_acceleration", counted)
    return calls


def _restored(params, start_time, state, hold):
    return beam.BeamRuntime(am, CONFIG, params, start_time=start_time, state=state,
                            hold=hold)


def _source(**parameters):
    """An initialized FmuState after 10 steps of 1 ms under a tip load."""
    params = dict(DEFAULTS, **parameters)
    runtime = beam.BeamRuntime(am, CONFIG, params, LOAD)
    for k in range(1, 11):
        assert runtime.advance(k * 1e-3, LOAD)[0]
    return states.FmuState(params, list(LOAD), 0.0, "initialized", runtime)


def _restore(snapshot, current):
    return states.checked(snapshot, current, identity=IDENTITY, specs=SPECS,
                          new_runtime=_restored)


def _same(a: dict, b: dict) -> bool:
    """Bitwise equality of two integrator states."""
    return a.keys() == b.keys() and all(
        np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes() for k in a)


def test_the_applied_forces_are_serialized_once():
    doc = json.loads(_source().snapshot(IDENTITY).to_bytes())
    assert set(doc["slave"]) == {"initialized", "parameters", "inputs", "start_time",
                                 "hold"}
    assert doc["slave"]["hold"] is None  # only a carried build has a root hold
    assert doc["integrator"]["forces"]["data"] == FORCES


def test_restoring_into_a_fresh_instance_makes_no_integrator(solves):
    snapshot = codec.decode(_source().snapshot(IDENTITY).to_bytes())
    solves.clear()
    restored = _restore(snapshot, states.FmuState(dict(DEFAULTS), [0.0] * N_INPUTS))
    assert solves == []  # no GeneralizedAlpha was made
    assert restored.mode == "initialized" and restored.inputs == LOAD
    assert restored.runtime.time == snapshot.integrator["t"]
    assert _same(restored.runtime.get_state(), snapshot.integrator)


def test_restoring_reuses_the_runtime_of_the_same_parameters(solves):
    current = _source()
    snapshot = current.snapshot(IDENTITY)
    assert current.runtime.advance(0.02, LOAD)[0]
    solves.clear()
    restored = _restore(snapshot, current)
    assert solves == [] and restored.runtime is current.runtime
    assert _same(restored.runtime.get_state(), snapshot.integrator)


def test_a_restored_runtime_continues_bit_identically(solves):
    source = _source(youngs_modulus=1.4e6)
    snapshot = codec.decode(source.snapshot(IDENTITY).to_bytes())
    restored = _restore(snapshot, _source()).runtime  # other parameters: a new runtime
    assert restored.parameters["youngs_modulus"] == 1.4e6
    for rt in (source.runtime, restored):
        for k in range(11, 21):
            assert rt.advance(k * 1e-3, LOAD)[0]
    assert _same(restored.get_state(), source.runtime.get_state())
    assert restored.output(0) == source.runtime.output(0)


def test_the_first_step_of_a_restored_runtime_solves_no_initial_accelerations(solves):
    snapshot = codec.decode(_source().snapshot(IDENTITY).to_bytes())
    restored = _restore(snapshot, states.FmuState(dict(DEFAULTS), [0.0] * N_INPUTS))
    solves.clear()
    assert restored.runtime.advance(0.011, LOAD)[0]  # GeneralizedAlpha.from_state
    assert solves == [] and restored.runtime.time == 0.011


def test_outputs_of_a_restored_state_are_the_saved_ones():
    source = _source()
    restored = _restore(source.snapshot(IDENTITY), states.FmuState(dict(DEFAULTS),
                                                                   [0.0] * N_INPUTS))
    n_outputs = layout.output_size(2, 3)  # 3 nodes in 2D
    assert [restored.runtime.output(j) for j in range(n_outputs)] == \
        [source.runtime.output(j) for j in range(n_outputs)]


def test_a_refused_state_leaves_the_reused_runtime_as_it_was():
    current = _source()
    before = current.runtime.get_state()
    snapshot = current.snapshot(IDENTITY)
    snapshot.integrator["torques"] = np.ones(3)
    with pytest.raises(ValueError, match="integrator field torques must be 0"):
        _restore(snapshot, current)
    assert _same(current.runtime.get_state(), before)


def test_inputs_beyond_the_float_range_are_refused_before_the_runtime_changes():
    current = _source()
    doc = json.loads(current.snapshot(IDENTITY).to_bytes())
    doc["slave"]["inputs"][0] = 10**400  # JSON allows the integer; no float holds it
    bad = codec.decode(json.dumps(doc).encode())
    assert current.runtime.advance(0.011, LOAD)[0]  # the runtime moves on from the state
    before = current.runtime.get_state()
    with pytest.raises(ValueError, match="inputs must be numbers within the float range"):
        _restore(bad, current)
    assert _same(current.runtime.get_state(), before)
