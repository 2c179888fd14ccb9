"""Generalized-alpha with steps far beyond the motion's periods, and its iteration matrix.

References: ``solve_static`` (``rho_inf = 0`` with steps ten times the slowest period
and more annihilates the motion: the plate comes to rest in static equilibrium), the
central-difference Jacobian of the step's residual (the iteration matrix is its
symmetric part, load stiffness of follower pressure, edge moments and torques
included), and the stepper's own continuation (a restored state goes on bit for bit).
"""
import numpy as np
import pytest

import ancf_model as am
from ancf_model.solvers import linear
from ancf_model.solvers.dynamics import coefficients

#: the plate FMU's default plate (fmu_src/parameters.py), clamped along x = 0
PLATE = dict(length=1.0, width=0.5, thickness=0.01, youngs_modulus=7e10,
             poisson_ratio=0.33, density=2700.0, supports={"left": "clamped"})
#: pressure [Pa] and a line load [N/m] along the free edge x = length (4 N in all)
LOADS = dict(pressure=-20.0, edge_loads={"right": (0.0, 0.0, -8.0)})


def test_large_quasi_static_steps_reach_the_static_solution_without_halving():
    """Ten steps of 0.5 s (the slowest period is 0.11 s) on the plate FMU's test case.

    The constant-acceleration predictor of the first steps lies far from the solution
    (the accelerations of the sudden load, times h^2 / 2: a 2 m deflection for a
    0.8 mm answer), where modified Newton stalls; the restart from q_n solves those
    steps, so none is halved.
    """
    model = am.rectangular_plate("plate48", nx=4, ny=2, **PLATE)
    static = am.solve_static(model, **LOADS)
    assert static.success, static.message
    integ = am.GeneralizedAlpha(model, h_max=0.5, rho_inf=0.0, **LOADS)
    assert all(integ.step_to(0.5 * k) for k in range(1, 11)), integ.message
    w = np.max(np.abs(static.positions - model.mesh.positions))
    # the residual motion after 10 steps: measured 1.4e-8 of the 0.8 mm deflection
    np.testing.assert_allclose(integ.positions(), static.positions, rtol=0, atol=1e-7 * w)
    # behaviour, not speed: no step was halved (each halving adds accepted steps; before
    # the restart 28 steps, 18 rejected attempts and 188 Newton iterations, 8 halvings
    # of the first step alone); the predictor's attempts that the restart rescued
    # are the rejected ones (measured 2: the first two steps), and Newton stays in
    # the tens of iterations (measured 70)
    assert integ.n_steps == 10
    assert integ.n_rejected <= 3
    assert integ.n_newton <= 120


def _step_residual(integ, loads, qm0, vm0, am0, h):
    """The reduced step residual as a function of the free coordinates ``z`` of the
    correction ``u`` of ``q_{n+1}`` (as ``GeneralizedAlpha._newton`` iterates it)."""
    model, d = integ.model, integ.model.dim
    a_m, a_f, gamma, beta = coefficients(integ.rho_inf)

    def residual(z):
        u = model.lift(z)
        qm = qm0 + (1 - a_f) * u
        acc = am0 + (1 - a_m) / (beta * h * h) * u
        nodal = np.concatenate((qm.reshape(-1, d), acc.reshape(-1, d)), axis=1)
        vm = vm0 + (1 - a_f) * gamma / (beta * h) * u
        return model.reduce(integ._dynamic_residual(nodal, vm, loads))
    return residual


CASES = {
    # a cantilever plate with free edges (an unsymmetric pressure stiffness) under
    # pressure and an edge moment, damped
    "plate48": (lambda: am.rectangular_plate("plate48", nx=2, ny=1, damping=1e-3, **PLATE),
                dict(pressure=-4e4, edge_moments={"right": 300.0})),
    "beam2d": (lambda: am.straight_beam("beam2d", n_elements=4, length=1.0, area=1e-4,
                                        second_moment=1e-9, youngs_modulus=1e9,
                                        density=1000.0, root="clamped"),
               dict(torques={-1: 0.8})),
    "beam3d": (lambda: am.straight_beam("beam3d", n_elements=3, length=1.0, area=1e-4,
                                        second_moment=1e-9, youngs_modulus=1e9,
                                        density=1000.0, root="clamped"),
               dict(torques={-1: (0.3, 0.5, 0.4)})),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_iteration_matrix_is_the_jacobian_of_the_step_residual(name):
    """At a deformed state at rest, the iteration matrix equals the symmetric part of
    the central-difference Jacobian of the step residual ``M a_m + Q_int(q_m, v_m) -
    Q_ext(q_m)`` with respect to ``q_{n+1}``, the load stiffness of the ``q``-dependent
    loads in it.  (At rest: the derivative of the damping force by ``q``, ``dC/dq v``,
    is not in it.)"""
    make, loads = CASES[name]
    model = make()
    rng = np.random.default_rng(3)
    h = 2e-3
    integ = am.GeneralizedAlpha(model, h_max=h, rho_inf=0.7, jit=False, **loads)
    n = model.n_red
    qm0 = model.expand(model.project(model.q0) + 0.05 * model.length
                       * rng.standard_normal(n) / np.sqrt(n))
    vm0, am0 = np.zeros(model.n_dof), model.lift(rng.standard_normal(n))
    step = integ.loading.step(integ._loads_at(0.0), integ._loads_at(0.0), 0.3)
    assert step.dependent
    residual = _step_residual(integ, step, qm0, vm0, am0, h)
    eps = 1e-6 * model.length
    jac = np.array([(residual(eps * e) - residual(-eps * e)) / (2 * eps)
                    for e in np.eye(n)]).T
    held = integ.loading.held_dependent()
    stored = integ._iteration_matrix(qm0, h, integ.rho_inf, held)
    assert model.linear_solver == "banded"
    sym = 0.5 * (jac + jac.T)
    scale = np.max(np.abs(sym))
    error = np.max(np.abs(linear.band_to_dense(stored) - sym))
    # central differences of a smooth residual: truncation ~eps^2, round-off ~1e-16
    # |r| / eps; measured 4e-11 to 7e-11 of the largest entry
    assert error <= 1e-8 * scale
    # the load stiffness is in it: without, the matrix misses (1 - af) K_L, measured
    # 1.3e4 (torques) to 1e5 (pressure and edge moment) times the differences' error
    without = linear.band_to_dense(integ._iteration_matrix(qm0, h, integ.rho_inf, None))
    assert np.max(np.abs(without - sym)) > 1e3 * error


def test_a_changed_pressure_refactors_and_a_restored_state_continues_bit_for_bit():
    """The factorization carries the pressure whose stiffness it holds: a new pressure
    (``set_loads``) refactors at the next step, a state saved before that step holds
    no factorization, and either state continues in a restored stepper exactly."""
    model = am.rectangular_plate("plate48", nx=2, ny=1, **PLATE)
    integ = am.GeneralizedAlpha(model, h_max=1e-3, rho_inf=0.9, pressure=-500.0)
    assert integ.step_to(3e-3)
    n_factor = integ.n_factorizations
    assert integ.step_to(4e-3) and integ.n_factorizations == n_factor  # reused
    integ.set_loads(pressure=-900.0)
    before_step = integ.get_state()
    assert before_step["factor_q"].size == 0  # due to refactor, as the original is
    assert integ.step_to(5e-3) and integ.n_factorizations == n_factor + 1
    after_step = integ.get_state()
    assert after_step["factor_q"].size > 0
    integ.step_to(8e-3)
    for saved, t in ((before_step, 4e-3), (after_step, 5e-3)):
        other = am.GeneralizedAlpha.from_state(model, saved)
        assert other.t == t and other.step_to(8e-3)
        np.testing.assert_array_equal(other.state.q, integ.state.q)
        assert other.n_factorizations == integ.n_factorizations
