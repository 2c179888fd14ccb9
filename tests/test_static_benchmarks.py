"""Static benchmarks of the planar ANCF thin beam against published and analytic results.

References
----------
* Mattiasson, K. (1981). Numerical results from large deflection beam and frame problems
  analysed by means of elliptic integrals. Int. J. Numer. Meth. Engng. 17, 145-153.
  Table in ``data/mattiasson1981_elastica.csv`` (Mattiasson 1981).
* Roll-up by an end moment: pure bending of the elastica gives a circle of radius
  R = EI/M; the tip lies at (R sin(L/R), R(1 - cos(L/R))), M = 2 pi EI/L closes it.
  The extensible Green model stretches slightly under pure bending; its exact uniform
  solution is derived in :func:`exact_roll_up`.
* Axial bar: tip displacement P L / (E A) (linear elasticity).
* Curved cantilever (quarter circle of radius R, clamped at one end, tip force):
  Castigliano's second theorem for the thin curved bar,
  U = int (N^2/EA + M^2/EI) ds / 2; derivation in :func:`castigliano_quarter_circle`.

Section used for the large-deflection problems: L = 2 m, 0.01 m x 0.01 m steel square
(E = 2.07e11 Pa), so EA L^2 / EI = 4.8e5 and axial strains stay below ~2e-5 at lam = 10:
the extensible model is within ~1e-5 L of the inextensible reference.
"""
from pathlib import Path

import numpy as np
import pytest

import ancf_model as am

DATA = Path(__file__).parent / "data"
from sections import STRAINS, LENGTH, SIDE, AREA, SECOND_MOMENT, YOUNG, DENSITY, EI, EA  # noqa: E402


def cantilever(strain, n_elements=16, root="clamped"):
    """Slender steel cantilever along +x with its root at the origin."""
    return am.straight_beam("beam2d", length=LENGTH, n_elements=n_elements,
                            youngs_modulus=YOUNG, density=DENSITY, area=AREA,
                            second_moment=SECOND_MOMENT, root=root,
                            origin=(0.0, 0.0), direction=(1.0, 0.0), strain=strain)


def mattiasson_table():
    """Rows (lam, u/L, v/L, phi) of Mattiasson (1981)."""
    return np.loadtxt(DATA / "mattiasson1981_elastica.csv", delimiter=",", comments="#")


def tip_rotation(slope):
    """Rotation [rad] of the tip slope from +x, clockwise positive."""
    return -np.arctan2(slope[1], slope[0])


_MATTIASSON = {}


def mattiasson_results(strain):
    """Errors (u/L, v/L, phi) against the table for lam = 1..10, solved once per model."""
    if strain not in _MATTIASSON:
        model = cantilever(strain)
        errors = []
        for lam, u_ref, v_ref, phi_ref in mattiasson_table():
            load = lam * EI / LENGTH**2
            st = am.solve_static(model, forces={-1: (0.0, -load)},
                                 n_increments=int(np.ceil(lam)))
            assert st.success, st.message
            u = (LENGTH - st.tip[0]) / LENGTH
            v = -st.tip[1] / LENGTH
            phi = tip_rotation(st.slopes[-1])
            errors.append((u - u_ref, v - v_ref, phi - phi_ref))
        _MATTIASSON[strain] = np.array(errors)
    return _MATTIASSON[strain]


@pytest.mark.parametrize("strain", STRAINS)
def test_mattiasson_tip_displacements(strain):
    err = mattiasson_results(strain)
    # Required accuracy 3e-4 (issue); the table is rounded to 5e-6 and axial
    # extension (EA L^2/EI = 4.8e5) shifts the tip by < 2e-5 L.
    assert np.max(np.abs(err[:, 0])) < 3e-4, err[:, 0]
    assert np.max(np.abs(err[:, 1])) < 3e-4, err[:, 1]


@pytest.mark.parametrize("strain", STRAINS)
def test_mattiasson_tip_rotation(strain):
    err = mattiasson_results(strain)
    # 3e-4 rad, i.e. < 3e-4 relative for phi in [0.46, 1.43] rad, the same relative
    # accuracy as the displacements; the table rounding is 5e-6 rad and the
    # extension effect on the rotation is O(lam EI/(EA L^2)) < 3e-5 rad.
    assert np.max(np.abs(err[:, 2])) < 3e-4, err[:, 2]
    # regression bound: 3x the measured 2.7e-5 (elastic line) and 1.4e-5 rad (Green),
    # 2026-12-16
    assert np.max(np.abs(err[:, 2])) < {"elastic-line": 8.2e-5, "green": 4.3e-5}[strain]


def roll_up(strain, fraction, n_increments=8):
    """Solve the cantilever under the end moment fraction * 2 pi EI / L."""
    moment = fraction * 2.0 * np.pi * EI / LENGTH
    st = am.solve_static(cantilever(strain), torques={-1: moment},
                         n_increments=n_increments)
    return st, moment


def exact_roll_up(strain, moment):
    """Uniform equilibrium of the extensible continuum under an end moment M.

    With stretch s = |r'| and rotation rate c = dtheta/dx (per reference length) the
    energy per length is EA e^2/2 + EI k^2/2 and the moment does work M c L.
    Elastic line (e = s - 1, k = c): decoupled, s = 1, c = M/EI -- the analytic
    circle R = EI/M. Green (e = (s^2 - 1)/2, k = c/s, the geometric curvature):
    d/dc gives c = M s^2/EI, d/ds gives EA e s = EI c^2/s^3, so e = M^2/(EA EI); for
    M = 2 pi EI/L, e = 8.2e-5 and the end turns 2 pi s^2 = 2 pi + 1.0e-3 rad.
    Returns the tip position, the tip rotation c L and the radius s/c.
    """
    if strain == "elastic-line":
        stretch = 1.0
    else:
        stretch = np.sqrt(1.0 + 2.0 * moment**2 / (EA * EI))
    rate = moment * stretch**2 / EI if strain == "green" else moment / EI
    radius = stretch / rate
    angle = rate * LENGTH
    return radius * np.array([np.sin(angle), 1.0 - np.cos(angle)]), angle, radius


@pytest.mark.parametrize("strain", STRAINS)
def test_roll_up_closes_circle(strain):
    st, moment = roll_up(strain, 1.0)
    assert st.success, st.message
    # Required by the issue: the tip returns to the root within 1e-3 L.
    assert np.hypot(*st.tip) < 1e-3 * LENGTH, st.tip
    tip, angle, radius = exact_roll_up(strain, moment)
    assert np.linalg.norm(st.tip - tip) < 1e-3 * LENGTH
    # regression bound: 3x the measured 1.06e-4 L of both strain models (2026-12-16)
    assert np.linalg.norm(st.tip - tip) < 3.2e-4 * LENGTH
    # The end turns by 2 pi (plus 1e-3 rad for Green). 1e-3 rad moves the tip by
    # R 1e-3 = 1.6e-4 L, so this is six times stricter than the position criterion.
    turned = np.arctan2(st.slopes[-1][1], st.slopes[-1][0])
    assert abs(turned - (angle - 2 * np.pi)) < 1e-3


@pytest.mark.parametrize("strain", STRAINS)
@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75])
def test_roll_up_intermediate_moments_on_circle(strain, fraction):
    st, moment = roll_up(strain, fraction, n_increments=6)
    assert st.success, st.message
    radius = EI / moment  # the analytic circle (inextensible)
    circle = radius * np.array([np.sin(LENGTH / radius), 1.0 - np.cos(LENGTH / radius)])
    # 2e-4 L: the discretisation error grows with the arc per element (roughly as its
    # 4th power: at 3/4 of the circle 0.32 of the full-circle error, for which the
    # issue allows 1e-3 L); the Green model stretches by M^2/(EA EI) <= 4.6e-5 here,
    # moving its exact tip by <= 1.03e-4 L off the inextensible circle (exact_roll_up).
    assert np.linalg.norm(st.tip - circle) < 2e-4 * LENGTH, (st.tip, circle)
    tip, angle, radius = exact_roll_up(strain, moment)
    assert np.linalg.norm(st.tip - tip) < 2e-4 * LENGTH, (st.tip, tip)
    # regression bound: 3x the measured 3.3e-7, 8.2e-6 and 4.3e-5 L (both strain
    # models, 2026-12-16)
    assert np.linalg.norm(st.tip - tip) < {0.25: 1e-6, 0.5: 2.5e-5, 0.75: 1.3e-4}[fraction] \
        * LENGTH
    # Every node lies on the circle through the root with centre (0, R).
    dist = np.hypot(st.positions[:, 0], st.positions[:, 1] - radius)
    assert np.max(np.abs(dist - radius)) < 2e-4 * LENGTH
    # End rotation (same tolerance as for the closed circle).
    turned = np.arctan2(st.slopes[-1][1], st.slopes[-1][0]) % (2 * np.pi)
    assert abs(turned - angle) < 1e-3


@pytest.mark.parametrize("strain", STRAINS)
def test_axial_tip_load_linear_bar(strain):
    # The clamp fixes the slope direction only, so the stretch at the root is free
    # and the cubic Hermite field reproduces the uniform strain P/EA exactly.
    load = 1e-6 * EA  # strain 1e-6: quadratic (Green) terms are 1e-6 relative
    st = am.solve_static(cantilever(strain, n_elements=4), forces={-1: (load, 0.0)})
    assert st.success, st.message
    expected = LENGTH * load / EA
    # 1e-5 relative: nonlinear strain terms are O(strain) = 1e-6 relative; the
    # Newton tolerance (1e-10 N residual) is 1e-8 of the load.
    assert st.tip[0] - LENGTH == pytest.approx(expected, rel=1e-5)
    assert abs(st.tip[1]) < 1e-12 * LENGTH  # no transverse response to an axial load


@pytest.mark.parametrize("strain", STRAINS)
def test_small_tip_load_linear_cantilever(strain):
    lam = 1e-3  # geometric nonlinearity ~0.1 lam^2 = 1e-7 relative (Mattiasson at lam=1)
    load = lam * EI / LENGTH**2
    st = am.solve_static(cantilever(strain, n_elements=4), forces={-1: (0.0, -load)})
    assert st.success, st.message
    # Hermite cubics contain the exact (cubic) linear solution; 1e-6 relative covers
    # the O(lam^2) nonlinearity and the Newton tolerance.
    assert -st.tip[1] == pytest.approx(load * LENGTH**3 / (3 * EI), rel=1e-6)
    assert tip_rotation(st.slopes[-1]) == pytest.approx(load * LENGTH**2 / (2 * EI),
                                                        rel=1e-6)


# ---------------------------------------------------------------- curved reference

RADIUS = 1.0


def quarter_circle(strain, n_elements=16):
    """Quarter circle of radius R from the origin (tangent +x) to (R, R) (tangent +y).

    Arc parameter theta = s/R: r = R (sin theta, 1 - cos theta), r' = (cos, sin).
    Clamped at the origin; the stress-free reference is the arc itself.
    """
    theta = np.linspace(0.0, np.pi / 2, n_elements + 1)
    positions = RADIUS * np.column_stack((np.sin(theta), 1.0 - np.cos(theta)))
    slopes = np.column_stack((np.cos(theta), np.sin(theta)))
    model = am.beam_from_nodes("beam2d", positions, slopes, youngs_modulus=YOUNG,
                               density=DENSITY, area=AREA, second_moment=SECOND_MOMENT,
                               root="clamped", strain=strain)
    return model, positions, slopes


def castigliano_quarter_circle():
    """Linear tip flexibility [m/N] of the clamped quarter circle (thin curved bar).

    With a tip force F the section at theta carries the bending moment
    M = (r_tip - r(theta)) x F = R (1 - sin theta) F_y - R cos theta F_x and the axial
    force N = F . t = F_x cos theta + F_y sin theta. Castigliano,
    delta_i = int (M dM/dF_i / EI + N dN/dF_i / EA) ds with ds = R dtheta, gives
    R^3/EI [[pi/4, -1/2], [-1/2, 3 pi/4 - 2]] + R/EA [[pi/4, 1/2], [1/2, pi/4]].
    (Energy U = int (N^2/EA + M^2/EI) ds / 2 of the uncoupled thin curved bar, the
    linearisation of the elastic-line model; the axial part is 2e-5 of the total.)
    """
    bending = RADIUS**3 / EI * np.array([[np.pi / 4, -0.5], [-0.5, 3 * np.pi / 4 - 2]])
    axial = RADIUS / EA * np.array([[np.pi / 4, 0.5], [0.5, np.pi / 4]])
    return bending + axial


def curved_tip_error(strain, n_elements, direction, size):
    """Relative error of the tip displacement against Castigliano; |delta| ~ size R."""
    model, positions, _ = quarter_circle(strain, n_elements)
    flex = castigliano_quarter_circle()
    force = size * RADIUS / flex[0, 0] * np.asarray(direction)
    st = am.solve_static(model, forces={-1: force})
    assert st.success, st.message
    expected = flex @ force
    return np.linalg.norm(st.tip - positions[-1] - expected) / np.linalg.norm(expected)


@pytest.mark.parametrize("strain", STRAINS)
def test_curved_beam_stress_free_at_rest(strain):
    model, positions, slopes = quarter_circle(strain)
    st = am.solve_static(model)
    assert st.success, st.message
    # Round-off: the reference itself must be the equilibrium.
    np.testing.assert_allclose(st.positions, positions, rtol=0, atol=1e-12 * RADIUS)
    np.testing.assert_allclose(st.slopes, slopes, rtol=0, atol=1e-12)
    integ = am.GeneralizedAlpha(model, h_max=1e-3, gravity=np.zeros(2))
    energy = integ.energies()
    # Strain energy of the reference is zero up to round-off: EA * L * eps^2 with
    # eps ~ 1e-15 gives < 1e-15 J.
    assert abs(energy["strain"]) < 1e-15 * EI / RADIUS


@pytest.mark.parametrize("strain", STRAINS)
def test_curved_beam_free_motion_stays_at_rest(strain):
    model, positions, _ = quarter_circle(strain, n_elements=8)
    sim = am.simulate(model, t_end=0.01, dt=1e-3, gravity=np.zeros(2))
    assert sim.success, sim.message
    # No load and a stress-free reference: nothing may move (round-off only).
    drift = np.max(np.abs(sim.positions - positions[None]))
    assert drift < 1e-12 * RADIUS
    assert np.max(np.abs(sim.energies["strain"])) < 1e-15 * EI / RADIUS


@pytest.mark.parametrize("strain", STRAINS)
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0)])
def test_curved_cantilever_small_load_castigliano(strain, direction):
    err = curved_tip_error(strain, 16, direction, size=1e-5)
    # 1e-4, ten times the modelling floors: geometric nonlinearity ~ delta/R = 1e-5;
    # the Green curvature |r' x r''|/|r'|^3 couples stretch and bending, a relative
    # O(I/(A R^2)) = 8e-6 departure from the uncoupled bar. The discretisation error
    # of the curved cubics (membrane-bending coupling inside an element) converges at
    # order > 3 (next test) and is below this on 16 elements (5.6 deg per element).
    assert err < 1e-4, err


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0)])
def test_curved_cantilever_converges_to_castigliano(direction):
    # Elastic-line model = the uncoupled bar, so the error -> 0; |delta| = 1e-7 R keeps
    # the nonlinearity (~1e-7) below the 32-element error.
    errors = [curved_tip_error("elastic-line", n, direction, size=1e-7)
              for n in (8, 16, 32)]
    # Cubic Hermite elements: at least third order, i.e. >= 8x per halving.
    assert errors[1] < errors[0] / 8 and errors[2] < errors[1] / 8, errors


@pytest.mark.parametrize("load", ["distributed", "gravity"])
def test_uniform_load_on_a_cantilever_matches_linear_theory(load):
    """Small uniform load q [N/m]: w_tip = q L^4 / (8 EI) (Euler-Bernoulli)."""
    model = am.straight_beam("beam2d", length=LENGTH, n_elements=8, youngs_modulus=YOUNG,
                             density=DENSITY, area=AREA, second_moment=SECOND_MOMENT,
                             root="clamped")
    q = 1e-3 * EI / LENGTH**3  # w/L ~ 1.3e-4: geometric nonlinearity ~ (w/L)^2 ~ 2e-8
    if load == "distributed":
        st = am.solve_static(model, distributed=(0.0, -q))
    else:
        st = am.solve_static(model, gravity=(0.0, -q / (DENSITY * AREA)))
    assert st.success, st.message
    # cubic Hermite elements reproduce the quartic deflection's nodal values exactly in
    # linear theory; what remains is nonlinearity (~2e-8) and axial coupling: 1e-6
    assert st.tip[1] == pytest.approx(-q * LENGTH**4 / (8 * EI), rel=1e-6)
