"""The FMU, run by fmpy in a fresh interpreter, against the library it wraps.

The FMU must be a thin wrapper: with the same internal step it reproduces
``ancf_model.simulate`` to round-off, and a damped cantilever under a constant tip force
through ``node[n+1].F_y`` comes to rest at ``ancf_model.solve_static``'s solution.
"""
import numpy as np
import pytest

import ancf_model as am
from fmu_helpers import fmu2d, fmu3d, run_isolated  # noqa: F401

SIMULATE = """
from fmpy import simulate_fmu
result = simulate_fmu(ARGS["fmu"], stop_time=ARGS["stop"], output_interval=ARGS["dt"],
                      start_values=ARGS["start"])
H.emit({name: result[name].tolist() for name in result.dtype.names})
"""

#: the FMU's defaults (the very flexible pendulum of the issue)
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0, damping=0.0)


def _simulate_fmu(path, stop, dt, start=None):
    out = run_isolated(SIMULATE, fmu=str(path), stop=stop, dt=dt, start=start or {})
    return {k: np.array(v) for k, v in out.items()}


def _axes(dim):
    return "xyz"[:dim]


def _compare(fmu, sim, n_nodes, dim):
    """Largest deviation of each output group, relative to the group's magnitude."""
    index = np.searchsorted(sim.t, fmu["time"] - 1e-12)
    assert np.allclose(sim.t[index], fmu["time"], rtol=0.0, atol=1e-12)  # same instants
    groups = {
        "tip": (np.stack([fmu[f"tip.{a}"] for a in _axes(dim)], axis=1), sim.tip[index]),
        "nodes": (np.stack([[fmu[f"node[{i + 1}].{a}"] for a in _axes(dim)]
                            for i in range(n_nodes)]).transpose(2, 0, 1),
                  sim.positions[index]),
    }
    for kind in ("kinetic", "strain", "potential"):
        groups[kind] = (fmu[f"energy.{kind}"], sim.energies[kind][index])
    for name, (a, b) in groups.items():
        assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), name
    return {name: float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
            for name, (a, b) in groups.items()}


def test_fmu_reproduces_the_library(fmu2d):
    """Default parameters, 1 ms output interval, the default experiment (1 s)."""
    fmu = _simulate_fmu(fmu2d, stop=1.0, dt=1e-3)
    model = am.straight_beam("beam2d", n_elements=8, root="pinned", origin=(0.0, 0.0),
                             direction=(1.0, 0.0), **PENDULUM)
    sim = am.simulate(model, t_end=1.0, dt=1e-4, gravity=(0.0, -9.81), rho_inf=1.0)
    assert sim.success and len(fmu["time"]) == 1001
    errors = _compare(fmu, sim, 9, 2)
    # Same code and step sizes; the FMU only splits each 1 ms into 10 internal steps
    # computed as t0 + i*(t1 - t0)/10 instead of k*1e-4: round-off (~1e-16) in the step
    # times, grown by 10^4 steps of a nonlinear pendulum - observed ~3e-14.
    assert max(errors.values()) < 1e-9, errors
    assert fmu["tip.y"].min() < -1.0  # the pendulum really swung down


def test_3d_fmu_reproduces_the_library(fmu3d):
    start = {"direction_x": 1.0, "direction_y": 2.0, "direction_z": 3.0,
             "gravity_z": -2.0, "support": 2, "damping": 1e-3, "root_z": 0.5}
    fmu = _simulate_fmu(fmu3d, stop=0.1, dt=1e-3, start=start)
    model = am.straight_beam("beam3d", n_elements=4, root="clamped",
                             origin=(0.0, 0.0, 0.5), direction=(1.0, 2.0, 3.0),
                             **dict(PENDULUM, damping=1e-3))
    sim = am.simulate(model, t_end=0.1, dt=1e-4, gravity=(0.0, -9.81, -2.0))
    assert sim.success and len(fmu["time"]) == 101
    errors = _compare(fmu, sim, 5, 3)
    # As above, over 10^3 steps (the 3D element, out-of-plane gravity, damping).
    assert max(errors.values()) < 1e-9, errors


#: a stiffer, damped cantilever: E I = 20 N m^2, omega_1 = 17.8 rad/s
CANTILEVER = dict(length=1.0, area=1e-4, second_moment=1e-9, youngs_modulus=2e10,
                  density=7800.0)
TIP_FORCE = -20.0  # [N]; P L^2 / EI = 1: deflection ~0.3 L, well into the nonlinear range


def test_damped_cantilever_settles_at_the_static_solution(fmu2d):
    reference = am.straight_beam("beam2d", n_elements=8, root="clamped", **CANTILEVER)
    omega_1 = am.natural_frequencies(reference, 1)[0]
    # Stiffness-proportional damping mu: mode i decays at the slower root of
    # s^2 + mu w_i^2 s + w_i^2; mu = sqrt(2)/omega_1 makes the slowest rate omega_1/sqrt(2).
    mu = np.sqrt(2.0) / omega_1
    model = am.straight_beam("beam2d", n_elements=8, root="clamped", damping=mu,
                             **CANTILEVER)
    static = am.solve_static(model, forces={-1: (0.0, TIP_FORCE)})
    assert static.success
    start = dict(CANTILEVER, damping=mu, support=2, gravity_y=0.0, rho_inf=0.5,
                 max_internal_step=1e-3, **{"node[9].F_y": TIP_FORCE})
    fmu = _simulate_fmu(fmu2d, stop=1.5, dt=0.01, start=start)
    tip = np.array([fmu["tip.x"][-1], fmu["tip.y"][-1]])
    # Left-over motion ~0.3 m * exp(-omega_1 / sqrt(2) * 1.5 s) ~ 2e-9 m (observed
    # ~4e-10 m) plus Newton tolerances of 1e-10 L per step; the linear solution
    # (P L^3 / 3 EI = 0.333 m) differs by 3e-2 m.
    assert np.max(np.abs(tip - static.tip)) < 1e-7
    assert abs(tip[1] - TIP_FORCE * CANTILEVER["length"] ** 3 / 60.0) > 1e-2
    speed = np.hypot(fmu["tip.v_x"][-1], fmu["tip.v_y"][-1])
    assert speed < 1e-6  # ~omega_1 * 2e-9 m: at rest
    # At rest the support carries the load: reaction = -applied force.  Left-over inertia
    # ~ m omega^2 * 2e-9 m ~ 1e-6 N.
    assert abs(fmu["root.F_y"][-1] + TIP_FORCE) < 1e-4
    assert abs(fmu["root.F_x"][-1]) < 1e-4
    at_rest = am.GeneralizedAlpha(model, q0=static.q).energies()["strain"]
    # Energy is stationary at equilibrium: the 1e-9 m left-over gives ~1e-9 relative.
    assert fmu["energy.strain"][-1] == pytest.approx(at_rest, rel=1e-6)
