"""FMU state, reset, independent instances and every refused input, driven through fmpy.

Each test runs its FMU calls in a fresh interpreter outside the repository
(``fmu_helpers.run_isolated``), so the code that runs is the FMU's bundle.  "Bit-identical"
comparisons are exact float equality: restoring a state must reproduce the very same
arithmetic.
"""
import json

import numpy as np
import pytest

from fmu_helpers import fmu2d, fmu2d_16, fmu2d_pythonfmu, fmu3d, run_isolated  # noqa: F401

DT = 1e-3  # communication step [s]

ROLLBACK = """
f = H.Fmu(ARGS["fmu"], "a")
f.initialize()
t = f.run(0.0, ARGS["dt"], 20)
f.set({"node[9].F_y": -0.5, "node[5].F_x": 0.2})
t = f.run(t, ARGS["dt"], 5)
state = f.slave.getFMUstate()
serialized = bytes(f.slave.serializeFMUstate(state))
t_state = t
f.run(t, ARGS["dt"], 3); reference = f.outputs()
f.slave.setFMUstate(state)
f.run(t, ARGS["dt"], 3); again = f.outputs()
f.slave.setFMUstate(state)
f.set({"node[9].F_y": 0.3}); f.run(t, ARGS["dt"], 3); other = f.outputs()
f.slave.setFMUstate(state)          # restores the inputs, too
f.run(t, ARGS["dt"], 3); restored = f.outputs()
fresh = H.Fmu(ARGS["fmu"], "fresh", unzipdir=f.unzipdir)   # only instantiated
fresh.slave.setFMUstate(fresh.slave.deSerializeFMUstate(serialized))
fresh.run(t, ARGS["dt"], 3); deserialized = fresh.outputs()
changed = H.Fmu(ARGS["fmu"], "changed", unzipdir=f.unzipdir)
changed.initialize({"youngs_modulus": 2e6, "support": 2})    # other parameters
changed.run(0.0, ARGS["dt"], 2)
changed.slave.setFMUstate(changed.slave.deSerializeFMUstate(serialized))
params = changed.get(["youngs_modulus"])
changed.run(t, ARGS["dt"], 3); into_changed = changed.outputs()
H.emit({"reference": reference, "again": again, "other": other, "restored": restored,
        "deserialized": deserialized, "into_changed": into_changed, "params": params,
        "t": t_state, "serialized": serialized.decode("ascii")})
"""

FROM_BYTES = """
f = H.Fmu(ARGS["fmu"], "later")
f.slave.setFMUstate(f.slave.deSerializeFMUstate(ARGS["serialized"].encode("ascii")))
f.run(ARGS["t"], ARGS["dt"], 3)
H.emit(f.outputs())
"""


@pytest.fixture(scope="module")
def rollback(fmu2d):
    return run_isolated(ROLLBACK, fmu=str(fmu2d), dt=DT)


def test_get_step_set_step_is_bit_identical(rollback):
    assert rollback["again"] == rollback["reference"]


def test_the_state_includes_the_inputs(rollback):
    assert rollback["other"] != rollback["reference"]  # the changed input mattered
    assert rollback["restored"] == rollback["reference"]


def test_deserialized_into_a_fresh_instance(rollback):
    assert rollback["deserialized"] == rollback["reference"]


def test_the_state_includes_the_parameters(rollback):
    assert rollback["params"] == [0.7e6]
    assert rollback["into_changed"] == rollback["reference"]


def test_deserialized_in_another_process(rollback, fmu2d):
    later = run_isolated(FROM_BYTES, fmu=str(fmu2d), dt=DT, t=rollback["t"],
                         serialized=rollback["serialized"])
    assert later == rollback["reference"]


RESET_AND_PAIRS = """
a = H.Fmu(ARGS["fmu"], "a")
a.initialize({"youngs_modulus": 1.4e6}, {"node[9].F_y": -1.0})
a.run(0.0, ARGS["dt"], 10)
assert a.call("reset") == 0
default_after_reset = a.get(["youngs_modulus", "node[9].F_y"])
a.initialize()
a.run(0.0, ARGS["dt"], 10); after_reset = a.outputs()
b = H.Fmu(ARGS["fmu"], "b", unzipdir=a.unzipdir)
b.initialize(); b.run(0.0, ARGS["dt"], 10); fresh = b.outputs()
# two instances side by side, interleaved, different parameters and inputs
p = H.Fmu(ARGS["fmu"], "p", unzipdir=a.unzipdir)
q = H.Fmu(ARGS["fmu"], "q", unzipdir=a.unzipdir)
p.initialize()
q.initialize({"length": 0.8, "support": 2}, {"node[9].F_x": 0.5})
for k in range(15):
    p.slave.doStep(k * ARGS["dt"], ARGS["dt"]); q.slave.doStep(k * ARGS["dt"], ARGS["dt"])
pair = [p.outputs(), q.outputs()]
solo = []
for params, inputs in (({}, {}), ({"length": 0.8, "support": 2}, {"node[9].F_x": 0.5})):
    s = H.Fmu(ARGS["fmu"], "solo", unzipdir=a.unzipdir)
    s.initialize(params, inputs); s.run(0.0, ARGS["dt"], 15); solo.append(s.outputs())
# outputs in initialization mode reflect the parameters set so far
z = H.Fmu(ARGS["fmu"], "z", unzipdir=a.unzipdir)
z.slave.setupExperiment(startTime=0.0); z.slave.enterInitializationMode()
z.set({"length": 2.0, "angle": 0.5 * 3.141592653589793, "root_x": 0.25})
preview = z.get(["tip.x", "tip.y", "node[1].x"])
n_elements = z.slave.getInteger([z.variables["n_elements"].valueReference])
# a start time other than 0: the clock is shifted, the physics is not
w = H.Fmu(ARGS["fmu"], "w", unzipdir=a.unzipdir)
w.initialize(start_time=10.0)
shifted = {"from_zero": w.call("doStep", 0.0, ARGS["dt"])}
w.run(10.0, ARGS["dt"], 10)
nodes = [f"node[{i}].{a}" for i in range(1, 10) for a in "xy"]
shifted["positions"], shifted["reference"] = w.get(nodes), b.get(nodes)
H.emit({"defaults": default_after_reset, "after_reset": after_reset, "fresh": fresh,
        "pair": pair, "solo": solo, "preview": preview, "n_elements": n_elements,
        "shifted": shifted})
"""


@pytest.fixture(scope="module")
def reset_and_pairs(fmu2d):
    return run_isolated(RESET_AND_PAIRS, fmu=str(fmu2d), dt=DT)


def test_reset_restores_the_defaults(reset_and_pairs):
    assert reset_and_pairs["defaults"] == [0.7e6, 0.0]
    assert reset_and_pairs["after_reset"] == reset_and_pairs["fresh"]


def test_instances_are_independent(reset_and_pairs):
    pair, solo = reset_and_pairs["pair"], reset_and_pairs["solo"]
    assert pair[0] != pair[1]
    assert pair == solo


def test_outputs_in_initialization_mode(reset_and_pairs):
    tip_x, tip_y, root_x = reset_and_pairs["preview"]
    assert abs(tip_x - 0.25) < 1e-15 and tip_y == 2.0 and root_x == 0.25  # cos(pi/2) ~ 6e-17
    assert reset_and_pairs["n_elements"] == [8]


def test_start_time_shifts_the_clock_only(reset_and_pairs):
    shifted = reset_and_pairs["shifted"]
    assert shifted["from_zero"] == 2  # the FMU's time starts at 10 s
    # The same steps at t ~ 10 s carry the round-off of 10 s (~1e-15 s) in their sizes; that
    # can change a Newton iteration count, so positions agree to the Newton tolerance
    # (1e-10 * L per step), not bitwise.
    np.testing.assert_allclose(shifted["positions"], shifted["reference"], rtol=0.0,
                               atol=1e-9)


REFUSALS = """
import math
f = H.Fmu(ARGS["fmu"], "f")
twin = H.Fmu(ARGS["fmu"], "twin", unzipdir=f.unzipdir)
f.slave.setupExperiment(startTime=0.0)
out = {"before_init": f.call("doStep", 0.0, ARGS["dt"])}
f.slave.enterInitializationMode(); f.slave.exitInitializationMode()
twin.initialize()
t = f.run(0.0, ARGS["dt"], 5); twin.run(0.0, ARGS["dt"], 5)
reference = f.outputs()
out["wrong_time"] = f.call("doStep", t + 0.5, ARGS["dt"])
out["zero_step"] = f.call("doStep", t, 0.0)
out["negative_step"] = f.call("doStep", t, -ARGS["dt"])
out["nan_step"] = f.call("doStep", t, math.nan)
f.set({"node[3].F_x": math.nan}); out["nan_input"] = f.call("doStep", t, ARGS["dt"])
f.set({"node[3].F_x": 0.0, "node[9].F_y": -math.inf})
out["inf_input"] = f.call("doStep", t, ARGS["dt"])
f.set({"node[9].F_y": ARGS["huge"]}); out["newton"] = f.call("doStep", t, ARGS["dt"])
out["unchanged"] = f.outputs() == reference
f.set({"node[9].F_y": 0.0})
f.set({"youngs_modulus": 5e6})                  # fixed after initialization: ignored
out["parameter"] = f.get(["youngs_modulus"])
out["recovered"] = f.call("doStep", t, ARGS["dt"])
twin.slave.doStep(t, ARGS["dt"])
out["same_as_twin"] = f.outputs() == twin.outputs()
# round-off in the communication point: t summed vs t = k dt
s = H.Fmu(ARGS["fmu"], "summing", unzipdir=f.unzipdir); s.initialize()
t_sum, statuses = 0.0, set()
for k in range(30):
    statuses.add(s.call("doStep", t_sum, 0.001)); t_sum += 0.001
for k in range(30, 40):
    statuses.add(s.call("doStep", k * 0.001, 0.001))
out["roundoff_statuses"] = sorted(statuses)
out["t_sum_error"] = abs(t_sum - 0.03)
out["messages"] = f.messages
H.emit(out)
"""


@pytest.fixture(scope="module")
def refusals(fmu2d):
    return run_isolated(REFUSALS, fmu=str(fmu2d), dt=DT, huge=1e30)


def _messages(run, status):
    return [m[2] for m in run["messages"] if m[0] == status]


@pytest.mark.parametrize("key, text", [
    ("before_init", "not initialized"),
    ("wrong_time", "is not the FMU's current time"),
    ("zero_step", "communicationStepSize = 0.0 s; it must be > 0"),
    ("negative_step", "communicationStepSize = -0.001 s"),
    ("nan_step", "communicationStepSize = nan s"),
    ("nan_input", "input node[3].F_x = nan N is not finite"),
    ("inf_input", "input node[9].F_y = -inf N is not finite"),
    ("newton", "failed"),
])
def test_refused_steps_discard_with_a_message(refusals, key, text):
    assert refusals[key] == 2  # fmi2Discard
    assert any(text in m for m in _messages(refusals, 2))


def test_refused_steps_leave_the_state_unchanged(refusals):
    assert refusals["unchanged"]
    assert refusals["recovered"] == 0
    assert refusals["same_as_twin"]


def test_parameters_are_fixed_after_initialization(refusals):
    assert refusals["parameter"] == [0.7e6]
    assert any("fixed after initialization" in m for m in _messages(refusals, 1))


def test_communication_points_within_round_off_are_accepted(refusals):
    assert refusals["t_sum_error"] > 0.0  # the summed times really differ from k dt
    assert refusals["roundoff_statuses"] == [0]


BAD_PARAMETERS = """
import math
results = {}
for name, value in ARGS["cases"]:
    f = H.Fmu(ARGS["fmu"], name)
    status = f.initialize({name: value})
    results[name] = [status, [m[2] for m in f.messages if m[0] == 3]]
    f.free()
ok = H.Fmu(ARGS["fmu"], "ok")      # the process is still healthy
ok.initialize(); ok.run(0.0, 1e-3, 3)
results["ok"] = ok.get(["tip.y"])
H.emit(results)
"""

BAD_CASES = [("youngs_modulus", 0.0, "youngs_modulus = 0.0 Pa"),
             ("density", -1.0, "density = -1.0 kg/m3"),
             ("area", float("nan"), "area = nan m2"),
             ("second_moment", -1e-8, "second_moment = -1e-08 m4"),
             ("length", 0.0, "length = 0.0 m"),
             ("support", 3, "support = 3 is invalid: it must be an integer >= 0 and <= 2"),
             ("rho_inf", 2.0, "rho_inf = 2.0 is invalid: it must be a finite number >= 0 "
                              "and <= 1"),
             ("max_internal_step", -1e-4, "max_internal_step = -0.0001 s")]


#: FMI status of a refused call: the native binary reports fmi2Error; PythonFMU 0.7's
#: binary turns every Python exception into fmi2Fatal
REFUSED = {"native": 3, "pythonfmu": 4}


@pytest.fixture(scope="module", params=["native", "pythonfmu"])
def bad_parameters(request):
    cases = [[name, value] for name, value, _ in BAD_CASES]
    fmu = request.getfixturevalue("fmu2d" if request.param == "native" else
                                  "fmu2d_pythonfmu")
    return request.param, run_isolated(BAD_PARAMETERS, fmu=str(fmu), cases=cases)


@pytest.mark.parametrize("name, value, text", BAD_CASES)
def test_invalid_parameters_are_refused_at_initialization(bad_parameters, name, value,
                                                          text):
    binary, results = bad_parameters
    status, errors = results[name]
    assert status == REFUSED[binary]
    assert any(m.startswith("fmi2ExitInitializationMode refused:") and text in m
               for m in errors)


def test_refusals_do_not_corrupt_the_process(bad_parameters):
    assert bad_parameters[1]["ok"][0] < 0.0  # the pendulum falls


BAD_STATES = """
import os, re
f = H.Fmu(ARGS["fmu"], "source"); f.initialize(); f.run(0.0, 1e-3, 3)
good = bytes(f.slave.serializeFMUstate(f.slave.getFMUstate()))
states = {"garbage": b"\\x00\\x01garbage\\xff",
          "pickle": ("cos\\nsystem\\n(S'touch " + ARGS["marker"] + "'\\ntR.").encode(),
          "truncated": good[: len(good) // 2],
          "bad_parameter": good.replace(b'"youngs_modulus":700000.0',
                                        b'"youngs_modulus":-1.0'),
          "other_version": good.replace(b'"version":4', b'"version":7'),
          "bad_step_size": good.replace(b'"h_max":0.0001', b'"h_max":0.001'),
          "bad_counter": re.sub(rb'"n_steps":[0-9]+', b'"n_steps":-1', good)}
for key in ("fmu3d", "fmu16"):
    g = H.Fmu(ARGS[key], key); g.initialize(); g.run(0.0, 1e-3, 2)
    states[key] = bytes(g.slave.serializeFMUstate(g.slave.getFMUstate()))
results = {}
for name, data in states.items():
    h = H.Fmu(ARGS["fmu"], name, unzipdir=f.unzipdir)
    h.initialize()
    status_deserialize = h.call("deSerializeFMUstate", data)
    status_set, unchanged = None, None
    if status_deserialize == 0:  # only wrapped: checked when applied
        status_set = h.call("setFMUstate", h.slave.deSerializeFMUstate(data))
    after = H.Fmu(ARGS["fmu"], name + "-after", unzipdir=f.unzipdir)  # still works
    after.initialize(); after.run(0.0, 1e-3, 2)
    if status_deserialize != 0:  # refused at once: h goes on as if never asked
        h.run(0.0, 1e-3, 2); unchanged = h.outputs() == after.outputs()
    results[name] = [status_deserialize, status_set,
                     [m[2] for m in h.messages if m[0] == 3], after.get(["tip.x"]),
                     unchanged]
    h.free(remove=False); after.free(remove=False)
results["marker_exists"] = os.path.exists(ARGS["marker"])
results["changed"] = [states[k] != good for k in ("bad_parameter", "bad_step_size",
                                                    "bad_counter")]
H.emit(results)
"""


@pytest.fixture(scope="module", params=["native", "pythonfmu"])
def bad_states(request, fmu3d, fmu2d_16, tmp_path_factory):
    marker = tmp_path_factory.mktemp("marker") / "executed"
    fmu = request.getfixturevalue("fmu2d" if request.param == "native" else
                                  "fmu2d_pythonfmu")
    return request.param, run_isolated(BAD_STATES, fmu=str(fmu), fmu3d=str(fmu3d),
                                       fmu16=str(fmu2d_16), marker=str(marker))


@pytest.mark.parametrize("name, text", [
    ("garbage", "not an ancf-fmu state"),
    ("pickle", "not an ancf-fmu state"),
    ("truncated", "not an ancf-fmu state"),
    ("bad_parameter", "youngs_modulus = -1.0 Pa is invalid"),
    ("other_version", "version 7 is not supported"),
    ("bad_step_size", "integrator field h_max = 0.001 must equal the state's parameter "
                      "max_internal_step = 0.0001"),
    ("bad_counter", "state field 'n_steps' must be an integer in [0, 2**63 - 1], got -1"),
    ("fmu3d", "made by another FMU"),
    ("fmu16", "made by another FMU"),
])
def test_foreign_states_are_refused(bad_states, name, text):
    binary, results = bad_states
    deserialize, restore, errors, after, unchanged = results[name]
    if binary == "native":  # checked at once, where the FMU can say why
        assert deserialize == 3 and restore is None
        assert unchanged  # outputs after 2 steps bit-identical to a fresh instance's
        where = "fmi2DeSerializeFMUstate refused:"
    else:  # PythonFMU's hook has no instance to log through: checked when applied
        assert deserialize == 0 and restore == 4
        where = "fmi2SetFMUstate refused:"
    assert any(m.startswith(where) and text in m for m in errors)
    assert after[0] > 1.1  # a new instance in the same process still runs (tip.x ~ L)


def test_nothing_in_state_bytes_is_executed(bad_states):
    assert all(bad_states[1]["changed"])  # the edited blobs differ from the good one
    assert not bad_states[1]["marker_exists"]


def test_serialized_state_is_plain_json(rollback):
    doc = json.loads(rollback["serialized"])
    assert doc["format"] == "ancf-fmu-state" and doc["version"] == 4
    assert doc["model"] == {"model_identifier": "AncfBeam2D", "element": "beam2d",
                            "n_elements": 8}
