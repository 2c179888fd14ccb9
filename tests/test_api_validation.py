"""Bad arguments raise ``ValueError`` naming the argument and the offending value.

Reference: the public API of the beams-core issue ("bad arguments -> ValueError naming the
argument and the value") and shared/STYLE.md.
"""
import numpy as np
import pytest

import ancf_model as am

GOOD = dict(length=2.0, n_elements=4, youngs_modulus=2.07e11, density=7800.0,
            area=1e-4, second_moment=1e-8, root="clamped", origin=(0.0, 0.0),
            direction=(1.0, 0.0), strain="elastic-line")


def good_beam(**changes):
    return am.straight_beam("beam2d", **{**GOOD, **changes})


def value_strings(value):
    """Ways a message may spell a value: repr, str, general float format."""
    out = {repr(value), str(value)}
    if isinstance(value, float):
        out |= {f"{value:g}", f"{value:.1f}", f"{value:e}"}
    return out


def assert_names(excinfo, name, value=None):
    msg = str(excinfo.value)
    assert name in msg, msg
    if value is not None:
        assert any(s in msg for s in value_strings(value)), msg


@pytest.mark.parametrize("name, value", [
    ("length", -1.0),
    ("length", 0.0),
    ("n_elements", 0),
    ("n_elements", -3),
    ("density", -7800.0),
    ("youngs_modulus", -2.07e11),
    ("youngs_modulus", 0.0),
    ("area", -1e-4),
    ("second_moment", -1e-8),
    ("strain", "hookean"),
    ("root", "welded"),
    ("damping", -1.0),
])
def test_straight_beam_rejects_bad_value(name, value):
    with pytest.raises(ValueError) as excinfo:
        good_beam(**{name: value})
    assert_names(excinfo, name, value)


@pytest.mark.parametrize("direction", [(0.0, 0.0), (np.nan, 1.0)])
def test_straight_beam_rejects_bad_direction(direction):
    with pytest.raises(ValueError) as excinfo:
        good_beam(direction=direction)
    assert_names(excinfo, "direction")


def test_straight_beam_rejects_direction_of_wrong_dimension():
    with pytest.raises(ValueError) as excinfo:
        good_beam(direction=(1.0, 0.0, 0.0))
    assert_names(excinfo, "direction")


def test_straight_beam_rejects_unknown_element():
    with pytest.raises(ValueError) as excinfo:
        am.straight_beam("beam4d", **GOOD)
    assert_names(excinfo, "element", "beam4d")


def test_straight_beam_rejects_non_integer_elements():
    with pytest.raises(ValueError) as excinfo:
        good_beam(n_elements=2.5)
    assert_names(excinfo, "n_elements", 2.5)


def test_beam_from_nodes_rejects_mismatched_slopes():
    positions = np.column_stack((np.linspace(0, 1, 3), np.zeros(3)))
    with pytest.raises(ValueError) as excinfo:
        am.beam_from_nodes("beam2d", positions, np.tile((1.0, 0.0), (2, 1)),
                           youngs_modulus=1e9, density=1e3, area=1e-4,
                           second_moment=1e-8)
    assert_names(excinfo, "slopes")


@pytest.mark.parametrize("dt", [0.0, -1e-4])
def test_simulate_rejects_non_positive_step(dt):
    with pytest.raises(ValueError) as excinfo:
        am.simulate(good_beam(), t_end=0.01, dt=dt)
    assert_names(excinfo, "dt", dt)


def test_simulate_rejects_negative_end_time():
    with pytest.raises(ValueError) as excinfo:
        am.simulate(good_beam(), t_end=-1.0, dt=1e-3)
    assert_names(excinfo, "t_end", -1.0)


@pytest.mark.parametrize("node", [5, -6, 99])
def test_solve_static_rejects_node_out_of_range(node):
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), forces={node: (0.0, -1.0)})  # 5 nodes: 0..4
    assert_names(excinfo, "forces", node)


@pytest.mark.parametrize("vector", [(1.0, 2.0, 3.0), (1.0,)])
def test_solve_static_rejects_wrong_force_length(vector):
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), forces={-1: vector})
    assert_names(excinfo, "forces")


def test_solve_static_rejects_wrong_force_array_shape():
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), forces=np.zeros((4, 2)))  # model has 5 nodes
    assert_names(excinfo, "forces")


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_solve_static_rejects_non_finite_force(bad):
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), forces={-1: (0.0, bad)})
    assert_names(excinfo, "forces")


def test_solve_static_rejects_bad_torque_and_gravity():
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), torques={9: 1.0})
    assert_names(excinfo, "torques", 9)
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), gravity=(0.0, -9.81, 0.0))
    assert_names(excinfo, "gravity")


@pytest.mark.parametrize("name, value", [("n_increments", 0), ("max_iter", 0),
                                         ("tol", -1e-10)])
def test_solve_static_rejects_bad_solver_settings(name, value):
    with pytest.raises(ValueError) as excinfo:
        am.solve_static(good_beam(), forces={-1: (0.0, -1.0)}, **{name: value})
    assert_names(excinfo, name, value)
