"""What the FMI 2.0 standard and a CI user expect of the FMU as a whole (native binary).

Each test drives the FMU with fmpy in a fresh interpreter outside the repository
(``fmu_helpers.run_isolated``).  On the code before the native binary (PythonFMU 0.7's
binary) every one of them failed: fmi2Terminated stayed true after a Discard, refused
variable access was fmi2Fatal naming nothing, messages were dropped with logging off, the
library's warnings went to stderr, and every instantiation added a mapped binary and
``sys.path`` entry.
"""
import pytest

from fmu_helpers import fmu2d, fmu2d_pythonfmu, run_isolated  # noqa: F401

DT = 1e-3  # communication step [s]
OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3

RETRY = """
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated
f = H.Fmu(ARGS["fmu"], "retry")
f.initialize()
t = f.run(0.0, ARGS["dt"], 3)
status = lambda: [f.slave.getBooleanStatus(fmi2Terminated),
                  f.slave.getRealStatus(fmi2LastSuccessfulTime)]
out = {"t": t, "start": status()}
f.set({"node[9].F_y": 1e30})                     # Newton cannot carry this
out["discard"] = [f.call("doStep", t, ARGS["dt"])] + status()
out["repeated"] = [f.call("doStep", t, ARGS["dt"])] + status()   # the very same request
out["wrong_time"] = [f.call("doStep", t + 0.5, ARGS["dt"])] + status()
f.set({"node[9].F_y": -1.0})                     # the master changes something
out["recovered"] = [f.call("doStep", t, ARGS["dt"])] + status()
f.set({"node[9].F_y": 1e30})
f.call("doStep", t + ARGS["dt"], ARGS["dt"]); f.call("doStep", t + ARGS["dt"], ARGS["dt"])
f.slave.reset()
out["after_reset"] = status()
H.emit(out)
"""


@pytest.fixture(scope="module")
def retry(fmu2d):
    return run_isolated(RETRY, fmu=str(fmu2d), dt=DT)


def test_a_discard_does_not_terminate_the_simulation(retry):
    t = retry["t"]
    assert retry["start"] == [False, t]
    # the FMU can go on: not terminated, and the last successful time is the FMU's own
    assert retry["discard"] == [DISCARD, False, t]
    assert retry["wrong_time"] == [DISCARD, False, t]  # not the master's wrong t + 0.5
    assert retry["recovered"] == [OK, False, t + DT]
    assert retry["after_reset"] == [False, 0.0]


def test_repeating_the_refused_request_terminates(retry):
    """The same request is refused again (deterministic): stop, do not loop."""
    assert retry["repeated"] == [DISCARD, True, retry["t"]]


SIMULATE = """
import time
from fmpy import simulate_fmu
start = time.perf_counter()
result = simulate_fmu(ARGS["fmu"], stop_time=1.0, output_interval=1e-3,
                      start_values={"node[9].F_y": 1e30}, logger=lambda *a: None)
H.emit({"rows": len(result), "seconds": time.perf_counter() - start})
"""


def test_simulate_fmu_stops_at_a_persistent_failure(fmu2d):
    """fmpy's simulate_fmu retries a discarded step with the same size; it must end."""
    result = run_isolated(SIMULATE, fmu=str(fmu2d), timeout=120)
    assert result["rows"] <= 3  # the initial sample and the sample at the failure


ACCESS = """
f = H.Fmu(ARGS["fmu"], "access")
vr = {name: v.valueReference for name, v in f.variables.items()}
out = {"unknown_set": f.call("setReal", [9999], [1.0]),
       "unknown_get": f.call("getReal", [9999]),
       "output": f.call("setReal", [vr["tip.x"]], [1.0]),
       "constant": f.call("setInteger", [vr["n_elements"]], [3]),
       "type": f.call("getInteger", [vr["length"]]),
       "boolean": f.call("getBoolean", [vr["support"]])}
f.initialize()
t = f.run(0.0, 1e-3, 4)
out["second_init"] = f.call("exitInitializationMode")
out["enter_again"] = f.call("enterInitializationMode")
out["time_kept"] = f.call("doStep", t, 1e-3)           # still at t, not restarted
out["tiny"] = f.call("doStep", t + 1e-3, 1e-300)
out["messages"] = f.messages
out["vr"] = vr
H.emit(out)
"""


@pytest.fixture(scope="module")
def access(fmu2d):
    return run_isolated(ACCESS, fmu=str(fmu2d))


@pytest.mark.parametrize("key, text", [
    ("unknown_set", "value reference 9999 is not a variable of AncfBeam2D"),
    ("unknown_get", "value reference 9999 is not a variable of AncfBeam2D"),
    ("output", "tip.x (value reference {tip.x}) is an output: it cannot be set"),
    ("constant", "n_elements (value reference {n_elements}) is a constant: it cannot be "
                 "set"),
    ("type", "length (value reference {length}) is of type Real, not Integer: use "
             "fmi2GetReal"),
    ("boolean", "support (value reference {support}) is of type Integer, not Boolean"),
    ("second_init", "the FMU is already initialized (at t = 0.004 s)"),
    ("enter_again", "the FMU is already initialized"),
])
def test_bad_calls_are_errors_that_name_the_cause(access, key, text):
    for name, vr in access["vr"].items():
        text = text.replace("{" + name + "}", str(vr))
    assert access[key] == ERROR  # refused; the instance can still be used
    assert any(m[0] == ERROR and text in m[2] for m in access["messages"])


def test_a_second_initialization_does_not_restart_the_run(access):
    assert access["time_kept"] == OK


def test_a_step_too_short_to_compute_is_a_discard(access):
    assert access["tiny"] == DISCARD


LOGGING = """
import io, sys
quiet = H.Fmu(ARGS["fmu"], "quiet", logging_on=False)
out = {"refused": quiet.initialize({"youngs_modulus": -1.0})}
quiet.free(remove=False)
quiet = H.Fmu(ARGS["fmu"], "quiet2", logging_on=False)
quiet.initialize()
captured, sys.stderr = sys.stderr, io.StringIO()
quiet.set({"node[9].F_y": 1e30}); out["failed_step"] = quiet.call("doStep", 0.0, 1e-3)
out["stderr"], sys.stderr = sys.stderr.getvalue(), captured
loud = H.Fmu(ARGS["fmu"], "loud", logging_on=True, unzipdir=quiet.unzipdir)
loud.initialize()
switched = H.Fmu(ARGS["fmu"], "switched", logging_on=False, unzipdir=quiet.unzipdir)
out["unknown_category"] = switched.call("setDebugLogging", True, ["logNothing"])
switched.slave.setDebugLogging(True, ["logAll"])
switched.initialize()
out.update(quiet=quiet.messages, loud=loud.messages, switched=switched.messages)
H.emit(out)
"""


@pytest.fixture(scope="module")
def logging_runs(fmu2d):
    return run_isolated(LOGGING, fmu=str(fmu2d))


def test_errors_and_discards_reach_the_logger_with_logging_off(logging_runs):
    assert logging_runs["refused"] == ERROR
    quiet = logging_runs["quiet"]
    assert any(m[0] == DISCARD and "failed" in m[2] for m in quiet)


def test_info_messages_only_with_logging_on(logging_runs):
    def infos(run):
        return [m for m in logging_runs[run] if m[0] == OK and "initialized:" in m[2]]
    assert not infos("quiet") and infos("loud") and infos("switched")
    assert logging_runs["unknown_category"] == ERROR


def test_library_warnings_go_to_the_fmi_logger_not_stderr(logging_runs):
    assert logging_runs["failed_step"] == DISCARD
    assert "step_to failed" not in logging_runs["stderr"]
    assert any(m[0] == WARNING and "ancf_model.solvers.dynamics: step_to failed" in m[2]
               for m in logging_runs["quiet"])


CYCLES = """
import gc, os, sys
def rss():
    with open("/proc/self/statm") as stream:
        return int(stream.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
def mapped():
    with open("/proc/self/maps") as stream:
        return sum(line.rstrip().endswith("AncfBeam2D.so") for line in stream)
def cycle(k):
    f = H.Fmu(ARGS["fmu"], f"cycle{k}")     # fmpy's default: a fresh extraction each
    f.initialize(); f.run(0.0, 1e-3, 2); f.free()
for k in range(ARGS["warm"]):
    cycle(k)
gc.collect()
path, before = list(sys.path), rss()
for k in range(ARGS["n"]):
    cycle(k)
gc.collect()
slaves = sorted(m for m in sys.modules if m.startswith("ancf_beam_"))
H.emit({"growth": rss() - before, "mapped": mapped(), "path_same": sys.path == path,
        "slave_modules": len(slaves)})
"""


def test_instantiate_free_cycles_do_not_accumulate(fmu2d):
    """200 instantiate/free cycles, each on a fresh extraction (PythonFMU's binary: +345 kB
    and one more mapped copy of the binary per cycle, one more sys.path entry)."""
    result = run_isolated(CYCLES, fmu=str(fmu2d), warm=20, n=200)
    # measured 3.3 MB over 200 cycles and the same 3.4 MB over 600: the allocator's
    # high-water mark settling, not a leak per cycle; 8 MB is 200 * 40 kB
    assert result["growth"] < 8 * 2**20
    assert result["mapped"] == 0  # fmpy unloaded every copy of the binary
    assert result["path_same"] and result["slave_modules"] == 1


THREADS = """
import threading
def run(name, force, out):
    try:
        f = H.Fmu(ARGS["fmu"], name)
        f.initialize({}, {"node[9].F_y": force})
        f.run(0.0, 1e-3, 50)
        out[name] = f.get(["tip.x", "tip.y"])
        f.free()
    except Exception as exc:  # the comparison below shows it
        out[name] = repr(exc)
forces = {f"t{k}": -0.1 * k for k in range(4)}
parallel, alone = {}, {}
threads = [threading.Thread(target=run, args=(n, F, parallel)) for n, F in forces.items()]
for t in threads: t.start()
for t in threads: t.join()
for n, F in forces.items():
    run(n, F, alone)
H.emit({"parallel": parallel, "alone": alone})
"""


def test_instances_in_threads_equal_instances_alone(fmu2d):
    """Hosts may instantiate and step instances from several threads: the binary takes
    the GIL per call and imports under one process-wide lock (without it, instances
    instantiated concurrently saw a half-imported slave module and failed), and each
    instance's arithmetic is its own (the same as running alone)."""
    import numpy as np

    result = run_isolated(THREADS, fmu=str(fmu2d))
    failed = {k: v for k, v in result["parallel"].items() if isinstance(v, str)}
    assert not failed and sorted(result["parallel"]) == sorted(result["alone"])
    for name, values in result["alone"].items():
        # same code and steps; 1e-12 rather than bit equality because a BLAS may split
        # a product differently while other threads compete for the cores (one run in
        # many under load differed, not reproduced since)
        np.testing.assert_allclose(result["parallel"][name], values, rtol=1e-12, atol=0.0)
    assert len({tuple(v) for v in result["alone"].values()}) == 4  # the forces differ


HOSTILE = """
import ctypes, io, sys
from fmpy.fmi2 import fmi2FMUstate
f = H.Fmu(ARGS["fmu"], "a"); f.initialize(); f.run(0.0, 1e-3, 2)
g = H.Fmu(ARGS["fmu"], "b", unzipdir=f.unzipdir); g.initialize()
c = f.slave.component
state = f.slave.getFMUstate()
out = {"size_null": f.call("fmi2SerializedFMUstateSize", c, state, None),
       "buffer_null": f.call("fmi2SerializeFMUstate", c, state, None, 100000),
       "other_instance": g.call("setFMUstate", state),
       "huge_nvr": f.call("fmi2GetReal", c, (ctypes.c_uint * 1)(0), 2**40,
                          (ctypes.c_double * 1)()),
       "null_category": f.call("fmi2SetDebugLogging", c, 1, 1,
                               (ctypes.c_char_p * 1)(None)),
       "g_time": g.get(["tip.x"])}
h = H.Fmu(ARGS["fmu"], "c", unzipdir=f.unzipdir)
out["exit_without_enter"] = h.call("exitInitializationMode")
out["enter"] = h.call("enterInitializationMode")
out["enter_twice"] = h.call("enterInitializationMode")
out["exit"] = h.call("exitInitializationMode")
out["setup_after"] = h.call("setupExperiment", None, 5.0, None)
h.run(0.0, 1e-3, 1)
out["terminate"] = h.call("terminate")
out["step_after_terminate"] = h.call("doStep", 1e-3, 1e-3)
out["reset"] = h.call("reset")
out["after_reset"] = h.initialize()
captured, sys.stderr = sys.stderr, io.StringIO()
x = H.Fmu(ARGS["fmu"], "extreme", unzipdir=f.unzipdir)
out["extreme"] = x.initialize({"length": 1e308})
out["stderr"], sys.stderr = sys.stderr.getvalue(), captured
from fmpy.fmi2 import FMU2Slave
wrong = FMU2Slave(guid="not-the-guid", unzipDirectory=f.unzipdir,
                  modelIdentifier=f.md.coSimulation.modelIdentifier, instanceName="w")
try:
    wrong.instantiate(callbacks=f._callbacks)
    out["wrong_guid"] = "instantiated"
except Exception as exc:
    out["wrong_guid"] = str(exc)
out["messages"] = f.messages + g.messages + h.messages + x.messages
H.emit(out)
"""


@pytest.fixture(scope="module")
def hostile(fmu2d):
    return run_isolated(HOSTILE, fmu=str(fmu2d))


@pytest.mark.parametrize("key, text", [
    ("size_null", "fmi2SerializedFMUstateSize: size is NULL"),
    ("buffer_null", "fmi2SerializeFMUstate: serializedState is NULL"),
    ("other_instance", "unknown FMU state (freed, or made by another instance)"),
    ("huge_nvr", "nvr = 1099511627776 is more than"),
    ("null_category", "fmi2SetDebugLogging: categories[0] is NULL"),
    ("exit_without_enter", "fmi2ExitInitializationMode is not allowed in the FMU's "
                           "state 'instantiated'"),
    ("enter_twice", "fmi2EnterInitializationMode is not allowed in the FMU's state "
                    "'initialization'"),
    ("setup_after", "fmi2SetupExperiment: the FMU is already initialized"),
    ("step_after_terminate", "the FMU was terminated (fmi2Terminate)"),
    ("extreme", "are their magnitudes physical?"),
])
def test_hostile_calls_are_errors_with_a_reason(hostile, key, text):
    """Found by an adversarial host: two of these segfaulted (NULL size or buffer), one
    restored another instance's state silently, the order of calls was not checked."""
    assert hostile[key] == ERROR
    assert any(m[0] == ERROR and text in m[2] for m in hostile["messages"]), text


def test_the_legal_sequence_around_the_hostile_calls_works(hostile):
    assert [hostile[k] for k in ("enter", "exit", "terminate", "reset",
                                 "after_reset")] == [OK] * 5
    assert hostile["g_time"][0] > 1.1  # b kept its own state (tip.x ~ L = 1.2 m)


def test_warnings_of_extreme_parameters_do_not_reach_stderr(hostile):
    assert "Warning" not in hostile["stderr"]


def test_a_wrong_guid_is_refused(hostile):
    assert hostile["wrong_guid"] != "instantiated"
