"""The stepper's state as plain data and the loading interface the solvers call.

``GeneralizedAlpha.export_state`` / ``import_state`` carry the complete internal state
(:mod:`ancf_model.solvers.checkpoint` only adds the format); ``from_state`` makes a
stepper from a saved state without the constructor's initial-acceleration solve.  The
solvers reach configuration-dependent loads (torques) only through
``Loading.dependent_force`` / ``dependent_stiffness``.
"""
import inspect

import numpy as np
import pytest

import ancf_model as am
from ancf_model import solvers
from ancf_model.loads import Loading
from ancf_model.solvers import checkpoint
from test_elements import complex_step_jacobian
from test_fmu_restore import solves  # noqa: F401 (the fixture counting initial solves)
from test_stepper import pendulum, same_state, stepper

# the numerics of both time-loop paths (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("time_loop_path")

HEADER = {"format", "element", "n_dof"}


def _loaded(**kw):
    """A pendulum stepper after 20 steps under a tip force and a tip torque."""
    integ = stepper(forces={-1: (0.2, 0.0)}, torques={-1: 0.01}, **kw)
    assert integ.step_to(0.02), integ.message
    return integ


def test_export_state_has_every_field_of_the_format_but_the_header():
    exported = _loaded().export_state()
    assert set(exported) | HEADER == checkpoint.FIELDS and not HEADER & set(exported)


def test_export_import_into_another_stepper_continues_bit_identically():
    a = _loaded(rho_inf=0.7)
    b = stepper(rho_inf=1.0, h_max=5e-4)
    b.import_state(a.export_state())
    assert b.rho_inf == 0.7 and b.h_max == a.h_max and b.n_steps == a.n_steps
    a.step_to(0.05)
    b.step_to(0.05)
    assert same_state(a, b) and a.work == b.work
    assert (a.n_newton, a.n_factorizations) == (b.n_newton, b.n_factorizations)


def test_exported_state_is_a_private_copy():
    integ = _loaded()
    exported = integ.export_state()
    exported["q"][:] = 0.0
    exported["forces"][:] = 0.0
    assert np.any(integ.state.q) and np.any(integ.loading.forces)


def test_from_state_solves_no_initial_accelerations_and_continues_bit_identically(solves):
    a = _loaded()
    saved = a.get_state()
    solves.clear()
    b = am.GeneralizedAlpha.from_state(pendulum(), saved, gravity=(0.0, -9.81))
    assert solves == []  # no M a = ... solve: the state's a is taken as it is
    assert all(np.array_equal(np.asarray(v), np.asarray(saved[k]))
               for k, v in b.get_state().items())
    a.step_to(0.05)
    b.step_to(0.05)
    assert solves == [] and same_state(a, b) and a.work == b.work


def test_from_state_equals_construction_then_set_state():
    saved = _loaded().get_state()
    via_set = stepper()
    via_set.set_state(saved)
    direct = am.GeneralizedAlpha.from_state(pendulum(), saved, gravity=(0.0, -9.81))
    model = pendulum()  # from data checked once (what from_state does in one call)
    parsed = am.GeneralizedAlpha.from_parsed(model, checkpoint.parse_state(model, saved),
                                             gravity=(0.0, -9.81))
    for integ in (via_set, direct, parsed):
        assert integ.step_to(0.04), integ.message
    for integ in (direct, parsed):
        assert same_state(via_set, integ)
        assert via_set.get_state()["n_newton"] == integ.get_state()["n_newton"]


def test_from_state_keeps_time_functions_of_the_loads():
    functions = dict(forces=lambda t: {-1: (0.3 * np.sin(40.0 * t), 0.1)},
                     torques=lambda t: {-1: 0.02 * np.cos(30.0 * t)})
    a = stepper(**functions)
    a.step_to(0.02)
    b = am.GeneralizedAlpha.from_state(pendulum(), a.get_state(), gravity=(0.0, -9.81),
                                       **functions)
    assert b.loading.time_dependent
    a.step_to(0.05)
    b.step_to(0.05)
    assert same_state(a, b)


# a factor at q = 0 (every slope zero) gives NaN stiffness: warned about, then refused
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("mutate,match", [
    (lambda d: d.pop("v"), "missing"),
    (lambda d: d.update(rho_inf=1.5), "rho_inf"),
    (lambda d: d.update(factor_q=np.full(d["n_dof"], np.nan)), "factor_q"),
    (lambda d: d.update(factor_q=np.zeros(d["n_dof"]), factor_h=1e-3), "factor_q, factor_h"),
])
def test_from_state_refuses_malformed_data(mutate, match):
    saved = _loaded().get_state()
    mutate(saved)
    with pytest.raises(ValueError, match=match):
        am.GeneralizedAlpha.from_state(pendulum(), saved)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # as above
def test_a_refused_import_changes_nothing():
    integ = _loaded()
    before = integ.get_state()
    bad = integ.export_state()
    bad["factor_q"] = np.zeros(integ.model.n_dof)  # all nodes at one point: K singular
    bad["q"] = np.zeros(integ.model.n_dof)
    with pytest.raises(ValueError, match="no usable iteration matrix"):
        integ.import_state(bad)
    after = integ.get_state()
    assert all(np.array_equal(np.asarray(after[k]), np.asarray(before[k])) for k in before)


@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_dependent_stiffness_is_the_derivative_of_the_dependent_force(element):
    model = am.straight_beam(element, length=1.0, n_elements=2, youngs_modulus=1e6,
                             density=1000.0, area=1e-3, second_moment=1e-8, root="clamped")
    rng = np.random.default_rng(7)
    torques = rng.standard_normal(model.n_nodes) if element == "beam2d" \
        else rng.standard_normal((model.n_nodes, 3))
    loading = Loading(model, forces=rng.standard_normal((model.n_nodes, model.dim)),
                      torques=torques)
    values, q = loading.held, model.q0 + 0.2 * rng.standard_normal(model.n_dof)
    ref = complex_step_jacobian(lambda x: loading.dependent_force(x, values), q)
    jac = loading.dependent_stiffness(q, values).toarray()
    # complex step is exact to round-off (no subtractive cancellation): 1e-12 relative
    np.testing.assert_allclose(jac, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    assert np.array_equal(loading.applied(q, values), loading.independent_force(values)
                          + loading.dependent_force(q, values))
    assert loading.depends_on_q(values)
    without = values._replace(torques=np.zeros_like(torques))
    assert not loading.depends_on_q(without)
    assert loading.dependent_stiffness(q, without) is None
    assert not np.any(loading.dependent_force(q, without))


def test_step_loads_are_the_exact_average_and_cached_while_the_values_stay():
    model = pendulum()
    loading = Loading(model, gravity=(0.0, -9.81), forces={-1: (1.0, 2.0)})
    earlier = loading.held
    later = earlier._replace(forces=3.0 * earlier.forces)
    step = loading.step(earlier, later, 0.25)
    np.testing.assert_array_equal(step.values.forces, 0.75 * later.forces
                                  + 0.25 * earlier.forces)
    assert np.array_equal(step.external, loading.gravity_force + step.applied)
    assert not step.dependent
    assert loading.step(earlier, later, 0.25) is step  # same arrays: cached
    assert loading.step(earlier, later, 0.5) is not step
    constant = loading.step(earlier, loading.held, 0.5)
    assert constant.values.forces is earlier.forces  # constant loads are not averaged


def test_no_solver_names_a_kind_of_configuration_dependent_load():
    for module in (solvers.dynamics, solvers.alpha_step, solvers.static, solvers.eigen,
                   solvers.readout, solvers.checkpoint):
        assert "torque_" not in inspect.getsource(module), module.__name__
