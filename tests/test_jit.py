"""The compiled time loop (ancf_model.jit) against the numpy path, its reference.

Every case runs once with ``jit=False`` (numpy) and once with ``jit=True``
(the numba loop) and compares tips, energies and the counters.  The two
paths evaluate the same formulas in a different order (per element and
Gauss point instead of arrays, sequential sums instead of BLAS), so they
agree to round-off, not bit for bit: tolerance 1e-12 relative to the
quantity's scale, a thousand times the ~1e-15 of one step, which leaves
room for the growth of round-off over a few hundred steps of a nonlinear
motion and still fails for any difference in the physics (a wrong term is
>= 1e-6 of the scale).  Newton iterations, factorizations and rejected
steps must be equal: the paths take the same decisions.
"""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import ancf_model as am

pytest.importorskip("numba")

#: relative agreement of the two paths (see the module docstring)
RTOL = 1e-12
COUNTERS = ("n_steps", "n_newton", "n_factorizations", "n_rejected")


def pendulum(element="beam2d", n=4, **kw):
    dim = 2 if element == "beam2d" else 3
    return am.straight_beam(element, length=1.2, n_elements=n, youngs_modulus=0.7e6,
                            density=5540.0, area=0.0018, second_moment=1.215e-8,
                            root=kw.pop("root", "pinned"), origin=np.zeros(dim), **kw)


def both(model, t_end=0.03, dt=1e-4, **kw):
    """The same simulation on both paths: (numpy, numba)."""
    out = [am.simulate(model, t_end, dt, jit=flag, **kw) for flag in (False, True)]
    assert [r.stats["path"] for r in out] == ["numpy", "numba"], out[1].stats
    assert all(r.success for r in out), [r.message for r in out]
    return out


def assert_same(ref, jit):
    """Tips, energies (each part) and counters agree (tolerances: module docstring)."""
    scale = np.max(np.abs(ref.positions))
    np.testing.assert_allclose(jit.tip, ref.tip, rtol=0, atol=RTOL * scale)
    np.testing.assert_allclose(jit.q, ref.q, rtol=0, atol=RTOL * np.max(np.abs(ref.q)))
    e_scale = max(np.max(np.abs(v)) for v in ref.energies.values())
    for key, value in ref.energies.items():
        np.testing.assert_allclose(jit.energies[key], value, rtol=0, atol=RTOL * e_scale,
                                   err_msg=key)
    assert {k: jit.stats[k] for k in COUNTERS} == {k: ref.stats[k] for k in COUNTERS}


@pytest.mark.parametrize("strain", ["elastic-line", "green"])
@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_falling_pendulum_agrees_with_the_numpy_path(element, strain):
    g = (0.0, -9.81) if element == "beam2d" else (0.0, -9.81, 0.0)
    ref, jit = both(pendulum(element, strain=strain), gravity=g, save_every=10)
    assert_same(ref, jit)
    # and the compiled run conserves energy as the numpy one does (rho_inf = 1):
    # drift below 1e-6 of m g L / 2 over 300 steps
    drift = np.max(np.abs(jit.energy - jit.energy[0]))
    assert drift < 1e-6 * 5540.0 * 0.0018 * 1.2 * 9.81 * 0.6


@pytest.mark.parametrize("strain", ["elastic-line", "green"])
@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_damped_curved_beam_with_forces_torques_and_parts_agrees(element, strain):
    dim = 2 if element == "beam2d" else 3
    s = np.linspace(0.0, 0.5 * np.pi, 5)
    pos = np.zeros((5, dim))
    pos[:, 0], pos[:, 1] = np.sin(s), 1.0 - np.cos(s)
    slo = np.zeros((5, dim))
    slo[:, 0], slo[:, 1] = np.cos(s), np.sin(s)
    parts = [am.PointMass("tip", 0.3), am.Spring(2, 500.0, damping=2.0),
             am.Spring("tip", 200.0, damping=1.0, anchor=1, rest_length=0.5)]
    with pytest.warns(am.CurvedReferenceWarning) if dim == 3 else _nothing():
        model = am.beam_from_nodes(element, pos, slo, youngs_modulus=1e7, density=2000.0,
                                   area=1e-3, second_moment=1e-8, damping=1e-3,
                                   attachments=parts, root="clamped", strain=strain)
    force = np.zeros(dim)
    force[-1] = 0.4
    torque = 0.05 if dim == 2 else np.array([0.0, 0.02, 0.05])
    ref, jit = both(model, t_end=0.02, gravity=-9.81 * np.eye(dim)[1], rho_inf=0.8,
                    forces={-1: force}, torques={2: torque}, distributed=0.5 * np.ones(dim))
    assert_same(ref, jit)
    assert ref.energies["work"][-1] != 0.0  # the loads did work


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_time_dependent_loads_and_prescribed_motion_agree():
    drive = am.Prescribed(position=lambda t: np.array([0.02 * np.sin(40 * t), 0.0]),
                          velocity=lambda t: np.array([0.8 * np.cos(40 * t), 0.0]))
    model = pendulum(n=4, root="clamped", supports={"root": drive})
    forces = lambda t: {-1: (0.0, 0.5 * np.sin(100 * t))}  # noqa: E731
    torques = lambda t: {2: 0.01 * t}  # noqa: E731
    ref, jit = both(model, gravity=(0.0, -9.81), forces=forces, torques=torques,
                    save_every=7)
    assert_same(ref, jit)
    assert ref.energies["work"][-1] != 0.0


def test_halved_steps_and_a_stepper_state_continue_identically():
    model = pendulum(n=4)
    steppers = [am.GeneralizedAlpha(model, h_max=5e-3, gravity=(0.0, -9.81), max_iter=3,
                                    jit=flag) for flag in (False, True)]
    for s in steppers:
        assert s.step_to(0.1)
    assert steppers[0].n_rejected > 0  # max_iter=3 forces halvings at this step (4 of 28)
    for key in COUNTERS:
        assert getattr(steppers[1], key) == getattr(steppers[0], key), key
    np.testing.assert_allclose(steppers[1].state.q, steppers[0].state.q, rtol=0,
                               atol=RTOL * 1.2)
    # continued from the numpy stepper's state, the two paths go on together
    data = steppers[0].get_state()
    cont = [am.GeneralizedAlpha.from_state(model, data, gravity=(0.0, -9.81), max_iter=3,
                                           jit=flag) for flag in (False, True)]
    for s in cont:
        assert s.step_to(0.15)
    assert cont[1].path == "numba" and cont[0].path == "numpy"
    np.testing.assert_allclose(cont[1].state.q, cont[0].state.q, rtol=0, atol=RTOL * 1.2)
    assert cont[1].n_newton == cont[0].n_newton


def test_a_failed_step_fails_alike_and_restores_the_state():
    model = pendulum(n=4)
    bad = lambda t: {-1: (0.0, np.nan if t > 0.0025 else 0.0)}  # noqa: E731
    out = []
    for flag in (False, True):
        s = am.GeneralizedAlpha(model, h_max=1e-3, gravity=(0.0, -9.81), forces=bad,
                                jit=flag)
        assert s.step_to(0.002)
        before = s.state.copy()
        assert not s.step_to(0.004)
        out.append(s)
        np.testing.assert_array_equal(s.state.q, before.q)  # the state of before the call
        assert s.status == "failed"
    assert out[1].message == out[0].message
    assert "invalid" in out[0].message
    # Newton failing (not an input): 1e300 N overflows the motion of one step (as in
    # test_failures.py), after halvings
    res = [am.simulate(model, 0.01, 1e-3, forces={-1: (0.0, -1e300)}, jit=flag)
           for flag in (False, True)]
    assert not res[0].success and not res[1].success
    assert res[1].message == res[0].message
    assert res[1].t.size == res[0].t.size
    assert {k: res[1].stats[k] for k in COUNTERS} == {k: res[0].stats[k] for k in COUNTERS}


def test_stats_say_which_path_ran_and_why_not_the_compiled_one():
    plate = am.rectangular_plate("plate48", length=1.0, width=1.0, thickness=0.01, nx=2,
                                 ny=2, youngs_modulus=2.1e11, poisson_ratio=0.3,
                                 density=7800.0, supports={"left": "clamped"})
    res = am.simulate(plate, 2e-4, 1e-4, gravity=(0.0, 0.0, -9.81),
                      edge_moments={"right": 1.0})
    assert res.stats["path"] == "numpy"
    assert res.stats["jit_reason"] == "edge moments not compiled"
    res = am.simulate(pendulum(), 2e-4, 1e-4, jit=False)
    assert (res.stats["path"], res.stats["jit_reason"]) == ("numpy", "jit=False")
    with am.jit.enabled(False):
        assert am.GeneralizedAlpha(pendulum()).jit_reason == "ANCF_MODEL_JIT=0"
    assert am.GeneralizedAlpha(pendulum()).path == "numba"
    with pytest.raises(ValueError, match="jit"):
        am.GeneralizedAlpha(pendulum(), jit="yes")


def _run(code, env=None):
    """Run ``code`` in a fresh interpreter (this checkout first on the path)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": root, **(env or {})}
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()


CASE = """
import warnings, numpy as np, ancf_model as am
m = am.straight_beam("beam2d", length=1.2, n_elements=4, youngs_modulus=0.7e6,
                     density=5540.0, area=0.0018, second_moment=1.215e-8, root="pinned")
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    r = [am.simulate(m, 0.01, 1e-4, gravity=(0.0, -9.81)) for _ in range(2)]
print(r[0].stats["path"]); print(r[0].stats["jit_reason"])
print(repr(float(r[1].tip[-1, 1]))); print(r[1].stats["n_newton"])
print(sum(issubclass(w.category, am.jit.CompileWarning) for w in caught))
"""


def test_without_numba_or_with_the_switch_off_the_numpy_path_runs_the_same():
    on = _run(CASE)
    off = _run(CASE, {"ANCF_MODEL_JIT": "0"})
    missing = _run("import sys; sys.modules['numba'] = None\n" + CASE)
    assert on[:2] == ["numba", ""]
    assert off[:2] == ["numpy", "ANCF_MODEL_JIT=0"]
    assert missing[0] == "numpy" and "numba is not installed" in missing[1]
    assert off[2:] == missing[2:]  # the numpy path, whatever turned it on
    assert abs(float(on[2]) - float(off[2])) <= RTOL * 1.2 and on[3] == off[3]


def test_a_failed_compilation_falls_back_to_numpy_with_one_warning():
    broken = ("import ancf_model.jit.kernels.loop as lp\n"
              "def fail(*a):\n    raise RuntimeError('no LLVM here')\n"
              "lp.run.compile = fail\n")
    out = _run(broken + CASE)
    assert out[0] == "numpy" and out[1].startswith("compilation failed (RuntimeError")
    assert out[-1] == "1"  # one warning for two simulations
    ref = _run(CASE, {"ANCF_MODEL_JIT": "0"})
    assert out[2:4] == ref[2:4]  # exactly the numpy path
