"""Calls that must come back, and states that must be refused, driven through fmpy.

* The internal grid does not depend on how the master accumulates t (counted in the
  serialized state, which holds the integrator's counters).
* A doStep that would take more than ``max_internal_steps`` internal steps, or internal
  steps too short to mean anything, is refused with fmi2Discard before integrating;
  ``max_internal_step`` has a lower bound.
* State blobs with integrator settings that do not fit their parameters, unknown keys or a
  size no state of the FMU can have are refused, and the instance keeps its state.

Each script runs in a fresh interpreter outside the repository (``run_isolated``).
"""
import json

import pytest

from fmu_helpers import fmu2d, run_isolated  # noqa: F401

#: fmi2Discard
DISCARD = 2
#: a refused state or parameter set: fmi2Error from the project's native binary,
#: fmi2Fatal from PythonFMU 0.7's (it reports every Python exception so)
REFUSED = (3, 4)

SUMMING = """
f = H.Fmu(ARGS["fmu"], "summing")
f.initialize(start_time=2.0)
t = 2.0
for _ in range(ARGS["n"]):
    f.slave.doStep(t, 1e-4)
    t += 1e-4                       # as many masters do: round-off accumulates in t
state = json.loads(bytes(f.slave.serializeFMUstate(f.slave.getFMUstate())))
H.emit(state["integrator"])
"""


def test_a_summing_master_gets_one_internal_step_per_communication_step(fmu2d):
    # from t = 2 s the summed t misses whole multiples of 1e-4 s by ~1e-12 relative:
    # before the fix 2,000 doSteps took 3,050 internal steps and 1,892 factorizations
    integrator = run_isolated(SUMMING, fmu=str(fmu2d), n=2000)
    assert integrator["n_steps"] == 2000 and integrator["n_rejected"] == 0
    # O(1): one factorization for a constant step (the pendulum needs no refresh in
    # 0.2 s, README: 1 in 1 s); 3 leaves room for another BLAS's round-off
    assert integrator["n_factorizations"] <= 3


STEPS = """
f = H.Fmu(ARGS["fmu"], "f")
f.initialize()
out = {"tiny": f.call("doStep", 0.0, 1e-300)}        # h * h underflows
out["tiny_unchanged"] = f.outputs()
t = f.run(0.0, 1e-3, 3)
reference = f.outputs()
out["huge"] = f.call("doStep", t, 1e6)               # 1e10 internal steps
out["huge_unchanged"] = f.outputs() == reference
out["after"] = f.call("doStep", t, 1e-3)
capped = H.Fmu(ARGS["fmu"], "capped", unzipdir=f.unzipdir)
capped.initialize({"max_internal_steps": 10})
out["ten"] = capped.call("doStep", 0.0, 1e-3)        # exactly 10 internal steps
out["eleven"] = capped.call("doStep", 1e-3, 1.1e-3)
fine = H.Fmu(ARGS["fmu"], "fine", unzipdir=f.unzipdir)
out["fine_init"] = fine.initialize({"max_internal_step": 1e-12})
fine.free(remove=False)
out["messages"] = f.messages + capped.messages + fine.messages
H.emit(out)
"""


@pytest.fixture(scope="module")
def steps(fmu2d):
    # a guard, not a timing: before the fix the 1e6 s step ran for hours
    return run_isolated(STEPS, timeout=300, fmu=str(fmu2d))


def _texts(run, statuses):
    return [m[2] for m in run["messages"] if m[0] in statuses]


def test_a_step_needing_too_many_internal_steps_is_discarded(steps):
    assert steps["huge"] == DISCARD
    assert any("communicationStepSize = 1000000.0 s needs 10000000000 internal steps of "
               "at most max_internal_step = 0.0001 s, more than max_internal_steps = "
               "100000" in m for m in _texts(steps, (DISCARD,)))
    assert steps["huge_unchanged"] and steps["after"] == 0


def test_max_internal_steps_caps_one_step(steps):
    assert steps["ten"] == 0 and steps["eleven"] == DISCARD
    assert any("needs 11 internal steps" in m and "max_internal_steps = 10" in m
               for m in _texts(steps, (DISCARD,)))


def test_a_step_too_short_to_mean_anything_is_discarded(steps):
    assert steps["tiny"] == DISCARD
    assert any("communicationStepSize = 1e-300 s at t = 0.0 s is shorter than the "
               "shortest internal step" in m for m in _texts(steps, (DISCARD,)))


def test_max_internal_step_has_a_lower_bound(steps):
    assert steps["fine_init"] in REFUSED
    assert any("max_internal_step = 1e-12 s is invalid: it must be a finite number >= "
               "1e-08" in m for m in _texts(steps, REFUSED))


BLOBS = """
import time
from fmpy.fmi1 import FMICallException
f = H.Fmu(ARGS["fmu"], "source"); f.initialize(); f.run(0.0, 1e-3, 3)
good = bytes(f.slave.serializeFMUstate(f.slave.getFMUstate()))
blobs = {"h_max_1e-12": good.replace(b'"h_max":0.0001', b'"h_max":1e-12'),
         "h_max_1e-300": good.replace(b'"h_max":0.0001', b'"h_max":1e-300'),
         "unknown_key": good.replace(b'"n_rejected":', b'"surprise":1,"n_rejected":'),
         "oversized": b"[" * 8_400_000 + b"]" * 8_400_000,
         "good": good}
results = {}
for name, data in blobs.items():
    h = H.Fmu(ARGS["fmu"], name, unzipdir=f.unzipdir)
    h.initialize({"youngs_modulus": 1.4e6}); h.run(0.0, 1e-3, 5)
    before = h.outputs()
    start = time.perf_counter()
    try:   # the native binary checks at deserialization already, PythonFMU's when applied
        status = h.call("setFMUstate", h.slave.deSerializeFMUstate(data))
    except FMICallException as exc:
        status = int(exc.status)
    elapsed = time.perf_counter() - start
    results[name] = {"status": status, "changed": h.outputs() != before,
                     "tampered": data != good, "seconds": elapsed,
                     "errors": [m[2] for m in h.messages if m[0] >= 3]}
    h.free(remove=False)
H.emit(results)
"""


@pytest.fixture(scope="module")
def blobs(fmu2d):
    return run_isolated(BLOBS, fmu=str(fmu2d))


@pytest.mark.parametrize("name, text", [
    ("h_max_1e-12", "integrator field h_max = 1e-12 must equal the state's parameter "
                    "max_internal_step = 0.0001"),
    ("h_max_1e-300", "integrator field h_max = 1e-300 must equal the state's parameter "
                     "max_internal_step = 0.0001"),
    ("unknown_key", "has unknown fields ['surprise']"),
    ("oversized", "serialized state of 16800000 bytes is larger than the"),
])
def test_states_that_do_not_fit_are_refused_and_the_state_is_kept(blobs, name, text):
    result = blobs[name]
    assert result["tampered"]
    assert result["status"] in REFUSED
    assert any("refused:" in m and text in m for m in result["errors"])
    assert not result["changed"]


def test_a_fitting_state_is_applied(blobs):
    assert blobs["good"]["status"] == 0 and blobs["good"]["changed"]  # other parameters

