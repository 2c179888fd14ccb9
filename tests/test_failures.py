"""Failure paths: load cutting recovers hard static loads; impossible problems report
``success=False`` with a message instead of raising or returning NaN.

References
----------
* Mattiasson (1981) elastica table (``data/mattiasson1981_elastica.csv``) and the
  roll-up circle (R = EI/M), as in test_static_benchmarks.py.
* A body without supports under a net force has no static equilibrium (the sum of the
  external forces must vanish); a load that becomes infinite has no finite motion.
"""
from pathlib import Path

import numpy as np
import pytest

import ancf_model as am

# the numerics of both time-loop paths (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("time_loop_path")

DATA = Path(__file__).parent / "data"
STRAINS = ("elastic-line", "green")

LENGTH = 2.0
SIDE = 0.01
YOUNG = 2.07e11
EI = YOUNG * SIDE**4 / 12.0


def beam(root="clamped", strain="elastic-line", n_elements=16):
    return am.straight_beam("beam2d", length=LENGTH, n_elements=n_elements,
                            youngs_modulus=YOUNG, density=7800.0, area=SIDE**2,
                            second_moment=SIDE**4 / 12.0, root=root, strain=strain)


def assert_finite_result(st):
    for name in ("tip", "positions", "slopes", "q"):
        assert np.all(np.isfinite(getattr(st, name))), name


@pytest.mark.parametrize("strain", STRAINS)
def test_full_elastica_load_in_one_increment(strain):
    lam, u_ref, v_ref, _ = np.loadtxt(DATA / "mattiasson1981_elastica.csv",
                                      delimiter=",", comments="#")[-1]
    assert lam == 10
    st = am.solve_static(beam(strain=strain), forces={-1: (0.0, -lam * EI / LENGTH**2)},
                         n_increments=1)
    assert st.success, st.message
    assert st.load_factor == pytest.approx(1.0, abs=0.0)  # the whole load is carried
    # Same accuracy as the incremental solution (3e-4, test_static_benchmarks.py).
    assert (LENGTH - st.tip[0]) / LENGTH == pytest.approx(u_ref, abs=3e-4)
    assert -st.tip[1] / LENGTH == pytest.approx(v_ref, abs=3e-4)


@pytest.mark.parametrize("strain", STRAINS)
def test_full_roll_up_moment_in_one_increment(strain):
    st = am.solve_static(beam(strain=strain), torques={-1: 2 * np.pi * EI / LENGTH},
                         n_increments=1)
    assert st.success, st.message
    assert st.load_factor == pytest.approx(1.0, abs=0.0)
    assert np.hypot(*st.tip) < 1e-3 * LENGTH  # closes the circle (issue tolerance)


MASS = 7800.0 * SIDE**2 * LENGTH  # [kg] of beam()


@pytest.mark.parametrize("loads, axis, net", [
    ({"forces": {-1: (0.0, -10.0)}}, "y", -10.0),
    ({"gravity": (0.0, -9.81)}, "y", -9.81 * MASS),
    ({"distributed": (3.0, 0.0)}, "x", 3.0 * LENGTH),
])
def test_free_beam_with_net_force_reports_failure(loads, axis, net):
    st = am.solve_static(beam(root="free", n_elements=4), **loads)
    assert st.success is False
    assert_finite_result(st)
    assert st.load_factor == 0.0  # the full load was never in equilibrium
    # found before any Newton iteration (it took 30 halvings of 30 iterations before),
    # and the message names the free axis and the net force, printed to 6 digits
    assert st.iterations == 0
    assert f"translation along {axis}" in st.message
    assert f"net force of {net:.6g} N along {axis}" in st.message


def test_free_plate_under_its_weight_reports_the_weight_at_once():
    plate = am.rectangular_plate("plate48", nx=2, ny=1, length=1.0, width=0.5,
                                 thickness=0.01, youngs_modulus=7e10, poisson_ratio=0.3,
                                 density=2700.0, supports={})
    st = am.solve_static(plate, gravity=(0.0, 0.0, -9.81))
    weight = -9.81 * 2700.0 * 1.0 * 0.5 * 0.01  # rho h A g [N]
    assert st.success is False and st.iterations == 0
    assert f"net force of {weight:.6g} N along z" in st.message


def test_a_spring_to_ground_holds_the_free_beam():
    # the same free beam, held only by a linear spring at its tip node: equilibrium
    # exists (the spring carries the force, F = k d), so the check must not refuse it
    k, force = 1000.0, -10.0  # [N/m], [N]
    model = am.straight_beam("beam2d", length=LENGTH, n_elements=4, youngs_modulus=YOUNG,
                             density=7800.0, area=SIDE**2, second_moment=SIDE**4 / 12.0,
                             root="free", attachments=[am.Spring(-1, k)])
    st = am.solve_static(model, forces={-1: (0.0, force)})
    assert st.success, st.message
    # the beam translates rigidly (nothing else loads it): the tip at (L, F/k) to
    # the solver's tolerance (1e-10 of L, relative)
    np.testing.assert_allclose(st.tip, (LENGTH, force / k), rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("bad", [np.inf, np.nan])
def test_dynamics_with_load_turning_non_finite_reports_failure(bad):
    # forces(t) is valid at the start and turns non-finite at 5 ms: this can only be
    # found inside the time loop, where numerical trouble is a status (the FMU maps
    # it to fmi2Discard), and the motion up to 5 ms stays available.
    def forces(t):
        f = np.zeros((5, 2))
        f[-1, 1] = bad if t > 5e-3 else -1.0
        return f

    sim = am.simulate(beam(n_elements=4), t_end=0.02, dt=1e-3, forces=forces,
                      gravity=(0.0, 0.0))
    assert sim.success is False
    assert isinstance(sim.message, str) and sim.message.strip()
    assert 0 < sim.t[-1] < 0.02
    assert np.all(np.isfinite(sim.tip)) and np.all(np.isfinite(sim.positions))


def test_dynamics_beyond_floating_point_reports_failure():
    # 1e300 N on a 1.6 kg beam: after one 1 ms step v ~ F t / m ~ 1e297 m/s and the
    # kinetic energy ~ 1e594 J overflows, so no finite motion exists in doubles.
    sim = am.simulate(beam(n_elements=4), t_end=0.01, dt=1e-3, gravity=(0.0, 0.0),
                      forces={-1: (0.0, -1e300)})
    assert sim.success is False
    assert isinstance(sim.message, str) and sim.message.strip()
    assert np.all(np.isfinite(sim.tip)) and np.all(np.isfinite(sim.energy))


@pytest.mark.parametrize("load", [1e12, 1e20, 1e30])
def test_dynamics_with_absurd_load_never_raises_or_returns_nan(load):
    # Strains of 5e4 and beyond: whether the integrator copes or gives up, it must
    # return finite data and a bool status, with a message when it gives up.
    sim = am.simulate(beam(n_elements=4), t_end=0.01, dt=1e-3, gravity=(0.0, 0.0),
                      forces={-1: (0.0, -load)})
    assert isinstance(sim.success, bool)
    assert np.all(np.isfinite(sim.tip)) and np.all(np.isfinite(sim.energy))
    if not sim.success:
        assert sim.message.strip()


def test_integrator_failure_restores_state():
    model = beam(n_elements=4)
    integ = am.GeneralizedAlpha(model, h_max=1e-3, rho_inf=1.0, gravity=(0.0, -9.81))
    assert integ.step_to(2e-3)
    before = (integ.t, integ.positions().copy(), integ.velocities().copy())
    f = np.zeros((model.n_nodes, 2))
    f[-1, 1] = 1e300  # no finite motion (see above)
    integ.set_forces(f)
    assert integ.step_to(4e-3) is False
    assert integ.message.strip()
    assert integ.t == before[0]
    np.testing.assert_array_equal(integ.positions(), before[1])  # bit-identical restore
    np.testing.assert_array_equal(integ.velocities(), before[2])
