"""Plate surface and edge loads (``ancf_model.plate_loads``).

References: finite differences of the follower pressure's force (its load
stiffness), the resultants of uniform loads (pressure x area, line load x
edge length, on flat and polar references).
"""
import numpy as np
import pytest

import ancf_model as am
from ancf_model import assembly, plate_loads


def strip(element="plate48"):
    return am.rectangular_plate(element, length=0.6, width=0.3, thickness=0.02, nx=2, ny=2,
                                youngs_modulus=1e7, poisson_ratio=0.3, density=1000.0)


def resultant(model, f):
    return f.reshape(model.n_nodes, -1, 3)[:, 0].sum(axis=0)


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27"])
def test_pressure_stiffness_matches_finite_differences(element):
    model = strip(element)
    q = model.q0 + 0.05 * np.random.default_rng(0).standard_normal(model.n_dof)
    k = assembly.full_csr(model, plate_loads.pressure_blocks(model, q, 500.0)).toarray()
    h = 1e-6
    for j in range(0, model.n_dof, 5):
        dq = np.zeros(model.n_dof)
        dq[j] = h
        fd = (plate_loads.pressure_force(model, q + dq, 500.0)
              - plate_loads.pressure_force(model, q - dq, 500.0)) / (2 * h)
        # the force is quadratic in q: central differences are exact up to round-off
        # (1e-16 |f| / h ~ 1e-9 of the 60 N/m entries)
        np.testing.assert_allclose(fd, k[:, j], rtol=0, atol=1e-7 * np.abs(k).max())


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27", "triangle27-bciz"])
def test_uniform_loads_have_the_right_resultants(element):
    model = strip(element)
    # flat reference: p n dA sums to p times the area along +z, to round-off
    np.testing.assert_allclose(resultant(model, plate_loads.pressure_force(model, model.q0,
                                                                           500.0)),
                               (0.0, 0.0, 500.0 * 0.18), atol=1e-12)
    for edge, length in (("left", 0.3), ("right", 0.3), ("bottom", 0.6), ("top", 0.6)):
        f = plate_loads.edge_map(model, edge) @ np.array([1.0, -2.0, 10.0])
        np.testing.assert_allclose(resultant(model, f), np.array([1.0, -2.0, 10.0]) * length,
                                   rtol=1e-13)


def test_edge_load_on_an_arc_uses_the_reference_arc_length():
    model = am.mapped_plate("plate48", lambda u, v: np.stack((u * np.cos(v), u * np.sin(v),
                                                               0 * u), -1),
                            u=(0.5, 1.0), v=(0.0, np.pi / 2), nu=4, nv=4, thickness=0.01,
                            youngs_modulus=1e7, poisson_ratio=0.3, density=1.0)
    f = plate_loads.edge_map(model, "right") @ np.array([0.0, 0.0, 1.0])
    # the quarter circle of radius 1 as interpolated by 4 cubic Hermite elements: its
    # length is pi/2 to O(h^4), measured 3.3e-5 relative
    assert resultant(model, f)[2] == pytest.approx(np.pi / 2, rel=1e-4)


def test_loads_on_other_elements_are_refused():
    beam = am.straight_beam("beam3d", length=1.0, n_elements=2, youngs_modulus=1e7,
                            density=1.0, area=1e-4, second_moment=1e-9)
    with pytest.raises(ValueError, match="plate element"):
        plate_loads.edge_map(beam, "right")
    with pytest.raises(ValueError, match="plate element"):
        am.solve_static(beam, pressure=1.0)
    with pytest.raises(ValueError, match="edge must be"):
        plate_loads.edge_map(strip(), "front")


@pytest.mark.parametrize("element", ["plate48", "triangle27"])
def test_edge_moment_stiffness_matches_finite_differences(element):
    model = strip(element)
    edges = {"right": (plate_loads.edge_points(model, "right"), 3.0),
             "bottom": (plate_loads.edge_points(model, "bottom"), -1.0)}
    q = model.q0 + 0.05 * np.random.default_rng(2).standard_normal(model.n_dof)
    k = plate_loads.edge_moment(model, q, edges, stiffness=True)[1].toarray()
    h = 1e-6
    for j in range(0, model.n_dof, 3):
        dq = np.zeros(model.n_dof)
        dq[j] = h
        fd = (plate_loads.edge_moment(model, q + dq, edges)
              - plate_loads.edge_moment(model, q - dq, edges)) / (2 * h)
        # central differences: truncation h^2 |f'''| ~ 1e-12, round-off 1e-16 |f| / h
        np.testing.assert_allclose(fd, k[:, j], rtol=0, atol=1e-7 * np.abs(k).max())


def test_an_end_moment_rolls_the_strip_into_a_full_circle():
    """Sze, Liu & Lo (2004) 3.2: L = 12, b = 1, h = 0.1, E = 1.2e6, nu = 0; the end moment
    M = 2 pi EI / L = 50 pi / 3 closes the circle (EI = E h^3 b / 12 = 100)."""
    model = am.rectangular_plate("plate48", length=12.0, width=1.0, thickness=0.1, nx=16,
                                 ny=2, youngs_modulus=1.2e6, poisson_ratio=0.0, density=1.0,
                                 supports={"left": "clamped"})
    st = am.solve_static(model, edge_moments={"right": 50 * np.pi / 3}, n_increments=20)
    assert st.success, st.message
    # the tip returns to the clamp; 16 cubic elements approximate the circle: measured
    # 4.3e-3 (3.6e-4 L) away; half the moment gives the half circle to 1.5e-4 L
    np.testing.assert_allclose(st.tip, (0.0, 0.5, 0.0), rtol=0, atol=1e-3 * 12.0)
    assert np.ptp(st.positions[:, 0]) == pytest.approx(2 * 12.0 / (2 * np.pi), rel=1e-3)


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27", "triangle27-bciz"])
def test_a_small_end_moment_bends_the_strip_as_a_beam(element):
    """Linear limit of the roll-up: a clamped strip (nu = 0, D = E h^3 / 12 per unit
    width) under an end moment m per unit width has the tip deflection m L^2 / (2 D)."""
    model = am.rectangular_plate(element, length=12.0, width=1.0, thickness=0.1, nx=8,
                                 ny=2, youngs_modulus=1.2e6, poisson_ratio=0.0, density=1.0,
                                 supports={"left": "clamped"})
    m, d = 0.01, 1.2e6 * 0.1**3 / 12
    st = am.solve_static(model, edge_moments={"right": m})
    assert st.success, st.message
    w = st.positions[model.mesh.node_sets["right"], 2]
    # the rotation m L / D = 1.2e-3 rad adds ~1e-7 of geometric nonlinearity (plate48 and
    # the Specht triangle, exact for a constant curvature, measured 1.2e-7 and 1.3e-7);
    # plate36 and BCIZ (diagonals coupling bending and twist) measured 2e-5 and 9.3e-5
    np.testing.assert_allclose(w, -m * 12.0**2 / (2 * d), rtol=1e-3)


def free_plate(element="plate48"):
    return am.rectangular_plate(element, length=0.6, width=0.3, thickness=0.02, nx=2, ny=1,
                                youngs_modulus=1e7, poisson_ratio=0.3, density=1000.0)


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27"])
def test_a_pressure_set_while_stepping_accelerates_a_free_plate_rigidly(element):
    """Uniform pressure on a free flat plate: a rigid translation along +n at p / (rho h);
    the alpha-averaged accelerations (rho_inf = 1) integrate it exactly from a start at
    rest without load: z = p t^2 / (2 rho h)."""
    model = free_plate(element)
    integ = am.GeneralizedAlpha(model, h_max=1e-3)
    integ.set_loads(pressure=50.0)
    assert integ.step_to(0.02), integ.message
    z = integ.positions()[:, 2]
    # round-off of 20 steps (the positions are 1e-3 m)
    np.testing.assert_allclose(z, 50.0 / (1000.0 * 0.02) * 0.02**2 / 2, rtol=1e-10)


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
def test_edge_loads_set_while_stepping_give_the_momentum_of_their_resultant():
    """A free plate under a line load on its right edge: momentum F t (rho_inf = 1
    conserves the balance of linear momentum exactly), F = load x width."""
    model = free_plate("triangle27")
    integ = am.GeneralizedAlpha(model, h_max=1e-3)
    assert integ.step_to(0.005)
    integ.set_loads(edge_loads={"right": (2.0, -1.0, 3.0)})
    assert integ.step_to(0.02), integ.message
    momentum = (model.mass_matrix @ integ.state.v).reshape(model.n_nodes, -1, 3)[:, 0]
    # round-off of the accumulated velocities
    np.testing.assert_allclose(momentum.sum(axis=0), np.array([2.0, -1.0, 3.0]) * 0.3
                               * 0.015, rtol=1e-9)


def test_held_surface_loads_are_saved_and_restored_bit_for_bit():
    model = free_plate()
    integ = am.GeneralizedAlpha(model, h_max=1e-3)
    integ.set_loads(pressure=50.0, edge_loads={"top": (0.0, 1.0, 0.0)})
    assert integ.step_to(0.003)
    saved = integ.get_state()
    assert saved["pressure"].tolist() == [50.0]
    assert saved["edge_loads"].reshape(4, 3)[plate_loads.EDGE_NAMES.index("top")].tolist() \
        == [0.0, 1.0, 0.0]
    assert integ.step_to(0.006)
    again = am.GeneralizedAlpha.from_state(model, saved)  # holds the saved loads
    assert again.step_to(0.006)
    assert again.state.q.tobytes() == integ.state.q.tobytes()
    bad = dict(saved, edge_loads=np.zeros(3))
    with pytest.raises(ValueError, match="edge_loads"):
        integ.set_state(bad)
    beam = am.straight_beam("beam2d", length=1.0, n_elements=2, youngs_modulus=1e7,
                            density=1.0, area=1e-4, second_moment=1e-9)
    stepper = am.GeneralizedAlpha(beam, h_max=1e-3)
    with pytest.raises(ValueError, match="plate element"):
        stepper.set_loads(pressure=1.0)
    state = dict(stepper.get_state(), pressure=np.ones(1))
    with pytest.raises(ValueError, match="pressure"):
        stepper.set_state(state)
