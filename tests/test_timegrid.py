"""The internal time grid of ``GeneralizedAlpha.step_to`` and its refusals.

What an FMI master relies on: the internal steps do not depend on how the master
accumulates its time (summing ``t += dt`` or computing ``t0 + k dt``), a request that
would take too many internal steps or steps too short to mean anything is refused
without stepping, and an arithmetic failure inside a step is a failed step (status,
message, state unchanged), never an exception.
"""
import math

import numpy as np
import pytest

import ancf_model as am
from ancf_model.solvers import timegrid

DT = 1e-4  # communication step = internal step h_max [s]


def pendulum(n_elements=2):
    """The FMU's default pendulum on a coarse mesh (cheap steps)."""
    return am.straight_beam("beam2d", length=1.2, n_elements=n_elements, youngs_modulus=0.7e6,
                            density=5540.0, area=0.0018, second_moment=1.215e-8,
                            root="pinned")


def stepper(t0=0.0, h_max=DT, **kw):
    return am.GeneralizedAlpha(pendulum(), h_max=h_max, gravity=(0.0, -9.81), t0=t0, **kw)


def snapshot(integ):
    s = integ.state
    return s.t, s.q.copy(), s.v.copy(), s.a.copy()


def assert_unchanged(integ, before):
    t, q, v, a = before
    assert integ.t == t
    for x, y in zip((integ.state.q, integ.state.v, integ.state.a), (q, v, a)):
        np.testing.assert_array_equal(x, y)  # bit-identical


@pytest.mark.parametrize("t0, t, h_max, n", [
    (0.0, 1e-4, 1e-4, 1),
    (2.0, 2.0 + 1e-4, 1e-4, 1),          # 1 + 2.2e-12: round-off of 2.0 + 1e-4
    (0.0, 1e-4 * (1 + 1e-10), 1e-4, 1),  # within 1e-9
    (0.0, 1e-4 * (1 + 1e-6), 1e-4, 2),   # a real excess: ceil
    (0.0, 2.5e-4, 1e-4, 3),
    (0.0, 3e-4 * (1 - 1e-10), 1e-4, 3),
    (0.0, 1e-14, 1e-4, 1),               # shorter than h_max: one step
    (1000.0, 1000.0 + 1e-4, 1e-4, 1),    # 1 + 2.3e-9 from round-off of 1000 + 1e-4
    (0.0, 1.0, 1e-4, 10000),
    (0.0, 1e300, 1e-300, math.inf),      # the ratio overflows
])
def test_step_count_rounds_within_round_off_else_ceils(t0, t, h_max, n):
    assert timegrid.internal_steps(t0, t, h_max) == n


N_CALLS = 5000  # communication steps of the accumulation test (0.5 s of swing)


@pytest.fixture(scope="module")
def exact_grid():
    """Positions after N_CALLS steps of DT from t = 0 on the exact grid k DT."""
    reference = stepper()
    for k in range(1, N_CALLS + 1):
        assert reference.step_to(k * DT)
    return reference.positions()


@pytest.mark.parametrize("accumulate", ["sum", "product"])
def test_internal_grid_does_not_depend_on_how_the_master_accumulates_time(accumulate,
                                                                           exact_grid):
    # communication steps of h_max from t0 = 2 s, where round-off of t is ~2e-12 of dt:
    # "t += dt" and "t0 + k dt" each miss whole multiples of h_max (before the fix, over
    # 10,000 steps: 20,000 half steps, or 15,248 steps and 8,298 factorizations)
    t0, n_calls = 2.0, N_CALLS
    integ, t = stepper(t0=t0), t0
    for k in range(1, n_calls + 1):
        t = t + DT if accumulate == "sum" else t0 + k * DT
        assert integ.step_to(t), integ.message
    assert integ.n_steps == n_calls and integ.n_rejected == 0
    # O(1) factorizations: with a constant step the iteration matrix is refreshed only
    # when the contraction rate exceeds REFACTOR_RATE; this swing needs one (measured
    # 1, as for 8 elements in the README); 3 leaves room for another BLAS's round-off,
    # against thousands when the step size alternates.
    assert integ.n_factorizations <= 3
    # the same motion as from t = 0 on the exact grid, with the same steps up to the
    # round-off of the times: positions agree to the Newton tolerance (1e-10 L per step),
    # as in test_fmu_state's shifted-clock test
    np.testing.assert_allclose(integ.positions(), exact_grid, rtol=0, atol=1e-9)


def test_too_many_internal_steps_are_refused_without_stepping():
    integ = stepper()
    assert integ.step_to(1e-3, max_steps=10)  # exactly 10 steps are allowed
    before, steps = snapshot(integ), integ.n_steps
    assert integ.step_to(1e-3 + 1e6, max_steps=100000) is False
    assert integ.status == "failed"
    assert "needs 10000000000 internal steps" in integ.message
    assert "max_steps = 100000" in integ.message and "h_max = 0.0001 s" in integ.message
    assert integ.n_steps == steps and integ.n_newton > 0
    assert_unchanged(integ, before)
    assert integ.step_to(2e-3, max_steps=10) and integ.status == "running"


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "10"])
def test_max_steps_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1"):
        stepper().step_to(1e-3, max_steps=bad)


def test_a_step_too_short_to_mean_anything_is_a_failure_not_an_exception():
    # 1e-300 s at t = 0: before the fix h * h underflowed to 0 and ZeroDivisionError escaped
    integ = stepper()
    assert integ.step_to(1e-3)
    before = snapshot(integ)
    assert integ.step_to(1e-3 + 1e-300) is True  # t + 1e-300 == t: nothing to do
    integ = stepper()
    before = snapshot(integ)
    assert integ.step_to(1e-300) is False
    assert integ.status == "failed"
    assert "shorter than the shortest meaningful step 1e-16 s" in integ.message
    assert integ.n_newton == 0
    assert_unchanged(integ, before)
    assert integ.step_to(DT) and integ.status == "running"


def test_arithmetic_failure_in_a_step_is_a_failed_step():
    # h_max = h = 1e-200 s is allowed (1e-12 of max(h_max, |t|) is 1e-212 s), but
    # 1 / (beta h^2) cannot be computed in doubles: h * h underflows to 0
    integ = stepper(h_max=1e-200)
    before = snapshot(integ)
    assert integ.step_to(1e-200) is False
    assert integ.status == "failed" and "arithmetic failure" in integ.message
    assert "ZeroDivisionError" in integ.message
    assert_unchanged(integ, before)


def test_halving_stops_at_the_shortest_meaningful_step():
    # loads that are invalid after t = 0 fail every attempt, however short: halving
    # (allowed 60 times) must stop where the halves would be shorter than
    # 1e-12 max(h_max, |t|) = 1e-16 s, i.e. after DT / 2**39 = 1.8e-16 s
    def forces(t):
        if t > 0.0:
            raise ValueError("no load after t = 0")
        return np.zeros((3, 2))

    integ = am.GeneralizedAlpha(pendulum(), h_max=DT, forces=forces, max_halvings=60)
    before = snapshot(integ)
    assert integ.step_to(DT) is False
    assert "loads at t = " in integ.message
    assert integ.n_rejected == 40  # depths 0 ... 39, one attempt each
    assert_unchanged(integ, before)
