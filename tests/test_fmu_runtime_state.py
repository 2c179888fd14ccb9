"""What the FMU runtime accepts as a state and as a step, without an FMU (in-process).

A state blob is refused before it is decoded when it is larger than any state of the FMU
can be; after decoding, every key must be known and every value in range and consistent
with the state's parameters.  A communication step that needs more internal steps than
``max_internal_steps``, or internal steps too short to mean anything, is refused before
integrating.  Every refusal names the field or parameter and what is allowed.
"""
import json
import math
import re

import numpy as np
import pytest

import ancf_model as am
from fmu_src.runtime import access, beam, checks, codec, layout
from fmu_src.variables import default_model, model_config, parameters, variables

ELEMENT, N_ELEMENTS = "beam2d", 2
N_INPUTS = layout.input_size(2, N_ELEMENTS + 1, carried=False)


def _specs(element=ELEMENT, n_elements=N_ELEMENTS):
    return [v.to_json() for v in variables(model_config(element, n_elements))
            if v.causality == "parameter"]


def _sizes(element, n_elements):
    return beam.sizes(default_model(model_config(element, n_elements)))


def _defaults(specs=None):
    return {s["name"]: s["start"] for s in (specs or _specs())}


def _runtime(**parameters):
    params = dict(_defaults(), **parameters)
    assert checks.check_parameters(_specs(), params) == []
    return beam.BeamRuntime(am, model_config(ELEMENT, N_ELEMENTS), params, [0.0] * N_INPUTS)


@pytest.fixture()
def stepped():
    """A runtime after 10 steps of 1 ms with a tip load, and its state."""
    rt = _runtime()
    inputs = [0.0] * (N_INPUTS - 1) + [-0.5]
    for k in range(1, 11):
        assert rt.advance(k * 1e-3, inputs)[0]
    return rt, rt.get_state()


# ------------------------------------------------------------------- size before decoding
def _no_json(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("json.loads must not be called on an oversized blob")
    monkeypatch.setattr(codec.json, "loads", refuse)


@pytest.mark.parametrize("size", [16_800_000, 64 * 2**20])
def test_oversized_blobs_are_refused_before_decoding(monkeypatch, size):
    limit = beam.max_state_bytes(_sizes(ELEMENT, 8), _defaults(_specs(ELEMENT, 8)))
    data = b"[" * (size // 2) + b"]" * (size // 2)
    _no_json(monkeypatch)
    with pytest.raises(codec.StateError, match=f"state of {size} bytes is larger than the "
                                                 f"{limit} bytes a state of this FMU can"):
        codec.decode(data, limit)


def test_the_hard_cap_holds_without_a_bound(monkeypatch):
    _no_json(monkeypatch)
    with pytest.raises(codec.StateError, match="larger than the 67108864 bytes"):
        codec.decode(b" " * (codec.MAX_BYTES + 1))
    with pytest.raises(codec.StateError, match="larger than the 67108864 bytes"):
        codec.decode(b" " * (codec.MAX_BYTES + 1), 10 * codec.MAX_BYTES)


def _longest(value):
    """The same structure with every number at its longest JSON text."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, float):
        return -2.2250738585072014e-308  # 24 characters, the longest repr of a double
    if isinstance(value, int):
        return -(2**63 - 1)  # a counter at its largest (20 characters)
    if isinstance(value, dict):
        return {k: _longest(v) for k, v in value.items()}
    return [_longest(v) for v in value]


@pytest.mark.parametrize("element, n_elements, root", [
    ("beam2d", 8, "support"), ("beam3d", 4, "support"), ("beam2d", 1, "support"),
    ("beam3d", 4, "prescribed")])
def test_the_size_bound_holds_every_state_of_the_fmu_and_is_a_few_kilobytes(
        element, n_elements, root):
    config = model_config(element, n_elements, root)
    specs = [v.to_json() for v in parameters(config)]
    dim = 2 if element == "beam2d" else 3
    n_inputs = layout.input_size(dim, n_elements + 1, root == "prescribed")
    params = dict(_defaults(specs), support=2)  # a carried clamp: the largest hold
    rt = beam.BeamRuntime(am, config, params, [1.0] * n_inputs)  # 3D: a direction
    assert rt.advance(1e-3, [1.0] * n_inputs)[0]
    integrator = rt.get_state()
    slave = {"initialized": True, "parameters": params,
             "inputs": [1.0] * n_inputs, "start_time": 0.0, "hold": rt.hold_state()}
    model = {"model_identifier": "AncfBeam2D", "element": element, "n_elements": n_elements}
    doc = json.loads(codec.Snapshot(model, slave, integrator).to_bytes())
    worst = json.dumps(_longest(doc)).encode()  # default separators: ", " and ": "
    limit = beam.max_state_bytes(_sizes(element, n_elements), _defaults(specs))
    assert len(worst) <= limit
    # tight enough to mean something: the worst case plus at most 3 kB (the 2 kB allowance
    # for keys and strings and slack per number), a few kB in all
    assert limit < len(worst) + 3000 and limit < 12_000


# ---------------------------------------------------------------------- keys and values
def _blob(stepped, change):
    rt, integrator = stepped
    slave = {"initialized": True, "parameters": dict(rt.parameters),
             "inputs": list(integrator["forces"]) + [0.0] * rt.dim, "start_time": 0.0,
             "hold": None}
    model = {"model_identifier": "AncfBeam2D", "element": ELEMENT, "n_elements": N_ELEMENTS}
    doc = json.loads(codec.Snapshot(model, slave, integrator).to_bytes())
    change(doc)
    return json.dumps(doc).encode()


@pytest.mark.parametrize("change, reason", [
    (lambda d: d["model"].update(extra=1), r"'model' must be an object .* with the keys"),
    (lambda d: d["slave"].update(start_time=math.nan), "'slave.start_time' must be a finite"),
    (lambda d: d["slave"].update(start_time=0), "'slave.start_time' must be a finite"),
    (lambda d: d["integrator"].update(n_steps={"__ndarray__": "int64", "shape": [1],
                                               "data": [2**70]}), "out of the int64 range"),
])
def test_codec_refuses_unknown_keys_and_values_out_of_range(stepped, change, reason):
    with pytest.raises(codec.StateError, match=reason):
        codec.decode(_blob(stepped, change))


def _integrator(stepped, **changes):
    _, integrator = stepped
    return dict(integrator, **changes)


@pytest.mark.parametrize("field, value, reason", [
    ("h_max", 1e-12, r"integrator field h_max = 1e-12 must equal the state's parameter "
                     r"max_internal_step = 0.0001"),
    ("h_max", 1e-300, "integrator field h_max = 1e-300 must equal"),
    ("rho_inf", 0.5, "integrator field rho_inf = 0.5 must equal the state's parameter "
                     "rho_inf = 1.0"),
    ("forces", np.zeros(N_INPUTS - 1), "state field 'forces' must be 6 finite numbers"),
    ("forces", np.full(N_INPUTS, np.nan), "state field 'forces' must be 6 finite numbers"),
    ("forces", ["x"] * N_INPUTS, "state field 'forces' must be a numeric array"),
    ("torques", np.ones(N_ELEMENTS + 1), "integrator field torques must be 0"),
    ("t", -1.0, r"integrator field t = -1.0 s must be >= the state's start time 0.0 s"),
    ("unknown", 1, r"unknown fields \['unknown'\]"),
])
@pytest.mark.parametrize("method", ["set_state", "check_state"])
def test_runtime_refuses_states_that_do_not_fit_and_changes_nothing(stepped, field, value,
                                                                    reason, method):
    rt, _ = stepped
    before = rt.get_state()
    with pytest.raises(ValueError, match=reason):
        getattr(rt, method)(_integrator(stepped, **{field: value}), 0.0)
    after = rt.get_state()
    assert all(np.array_equal(after[k], before[k]) for k in before)


def test_a_fitting_state_is_restored(stepped):
    rt, integrator = stepped
    twin = _runtime()
    twin.set_state(integrator, 0.0)
    assert twin.output(0) == rt.output(0) and twin.time == rt.time


def test_a_restored_runtime_continues_as_the_original_bit_for_bit(stepped):
    """Into a runtime with an integrator (the state imported once parsed) and into one
    without (the parsed values kept until a step needs the integrator)."""
    rt, integrator = stepped
    inputs = [0.0] * (N_INPUTS - 1) + [-0.5]
    rt.check_state(integrator, 0.0)  # a check changes nothing: rt goes on as it would
    into_integrator = _runtime()
    into_integrator.set_state(integrator, 0.0)
    pending = beam.BeamRuntime(am, model_config(ELEMENT, N_ELEMENTS), rt.parameters,
                               start_time=0.0, state=integrator)
    assert all(np.array_equal(v, integrator[k]) for k, v in pending.get_state().items())
    for runtime in (rt, into_integrator, pending):
        assert runtime.advance(0.015, inputs)[0]
    reference = rt.get_state()  # the original, continued: the same steps must follow
    for runtime in (into_integrator, pending):
        assert all(np.array_equal(v, reference[k]) for k, v in runtime.get_state().items())


def _carried():
    """A carried 2D runtime with a clamped root after one step, its state and hold."""
    config = model_config(ELEMENT, N_ELEMENTS, "prescribed")
    specs = [v.to_json() for v in parameters(config)]
    n_inputs = layout.input_size(2, N_ELEMENTS + 1, True)
    rt = beam.BeamRuntime(am, config, dict(_defaults(specs), support=2), [0.0] * n_inputs)
    assert rt.advance(1e-3, [0.0] * n_inputs)[0]
    return rt, rt.get_state(), rt.hold_state()


def test_check_state_checks_the_root_hold_and_leaves_it_as_it_was():
    rt, state, hold = _carried()
    moved = list(hold)
    moved[1] += 0.25  # root x [m]: a valid hold, other than the runtime's
    not_unit = list(hold)
    not_unit[5:7] = [2.0, 0.0]  # t0, x (2), v (2), then the direction (2): not a unit
    rt.check_state(state, 0.0, moved)
    assert rt.hold_state() == hold
    for method in (rt.check_state, rt.set_state):  # refused alike, nothing changed
        with pytest.raises(ValueError, match="the direction must be a unit vector"):
            method(state, 0.0, not_unit)
        assert rt.hold_state() == hold
    rt.set_state(state, 0.0, moved)  # what the check accepted, set_state sets
    assert rt.hold_state() == moved


# -------------------------------------------------------------------------- parameters
@pytest.mark.parametrize("name, value, text", [
    ("max_internal_step", 1e-12, "max_internal_step = 1e-12 s is invalid: it must be a "
                                 "finite number >= 1e-08"),
    ("max_internal_steps", 0, "max_internal_steps = 0 is invalid: it must be an integer >= 1"),
    ("support", 10**400, "support = 1000000000000000000000000000000000000... is invalid"),
])
def test_step_parameters_have_sound_bounds(name, value, text):
    problems = checks.check_parameters(_specs(), dict(_defaults(), **{name: value}))
    assert len(problems) == 1 and text in problems[0]


# ------------------------------------------------------------------------------ steps
def test_a_step_needing_too_many_internal_steps_is_refused_before_integrating():
    rt = _runtime()
    message = rt.check_step(1e6, 1e6)
    assert message == ("communicationStepSize = 1000000.0 s needs 10000000000 internal steps "
                       "of at most max_internal_step = 0.0001 s, more than "
                       "max_internal_steps = 100000; use a shorter communication step (or "
                       "raise max_internal_steps)")
    assert _runtime(max_internal_steps=10).check_step(1e-3, 1e-3) is None  # exactly 10
    assert "needs 11 internal steps" in _runtime(max_internal_steps=10).check_step(1.1e-3,
                                                                                    1.1e-3)
    # the runtime passes the cap to the library as well: refused there without stepping
    ok, text = _runtime(max_internal_steps=10).advance(1.1e-3, [0.0] * N_INPUTS)
    assert not ok and "more than max_steps = 10" in text


def test_a_step_too_short_to_mean_anything_is_refused_before_integrating():
    rt = _runtime()
    assert rt.check_step(1e-300, 1e-300) == (
        "communicationStepSize = 1e-300 s at t = 0.0 s is shorter than the shortest "
        "internal step 1e-16 s (1e-12 of max(max_internal_step, |t|))")
    assert rt.check_step(1e-3, 1e-3) is None


#: the SI unit of each kind of input, by name (the physics, not the variable table)
INPUT_UNITS = [(r"(node\[\d+\]|tip)\.F_[xyz]", "N"), (r"pressure", "Pa"),
               (r"root\.[xyz]", "m"), (r"root\.v_[xyz]", "m/s"), (r"root\.angle", "rad"),
               (r"root\.(omega|w_[xyz])", "rad/s"), (r"root\.a_[xyz]", "m/s2"),
               (r"root\.t_[xyz]", "")]


@pytest.mark.parametrize("element, root", [("plate48", "support"), ("beam2d", "prescribed"),
                                           ("beam3d", "prescribed")])
def test_a_non_finite_input_is_refused_in_its_unit(element, root):
    """The message of every input of these FMUs names its unit: N for forces, Pa for the
    pressure, m, m/s, rad, rad/s, m/s2 for the carried root, none for the dimensionless
    slope direction ``root.t_*``."""
    inputs = [v for v in variables(model_config(element, 2, root))
              if v.causality == "input"]
    names, units = [v.name for v in inputs], [v.unit for v in inputs]
    for k, name in enumerate(names):
        unit = [u for pattern, u in INPUT_UNITS if re.fullmatch(pattern, name)]
        assert len(unit) == 1, name  # every input is of one known kind
        values = [0.0] * len(names)
        values[k] = math.nan
        message = access.step_problem(0.0, 0.0, 1e-3, names, values, 1e-9, units)
        shown = f" {unit[0]}" if unit[0] else ""
        assert message.startswith(f"input {name} = nan{shown} is not finite"), message
