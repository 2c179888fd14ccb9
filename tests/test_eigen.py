"""Linear vibration of ANCF beams about the straight reference configuration.

References
----------
* Clamped-free Euler-Bernoulli beam: omega_n = (beta_n L)^2 sqrt(EI/(rho A L^4)),
  beta_n L the roots of cos x cosh x = -1 (``data/cantilever_frequencies.csv``, Blevins 1979); mode shape
  phi(x) = cosh bx - cos bx - s (sinh bx - sin bx), s = (cosh bL + cos bL)/(sinh bL + sin bL).
* Clamped-free bar: omega = (2n - 1) pi/(2L) sqrt(E/rho).
* Classical finite elements (cubic Hermite, consistent mass; e.g. Przemieniecki, Theory
  of Matrix Structural Analysis, 1968): linearised about the straight configuration,
  the ANCF thin beam is exactly the Hermite bending element plus a cubic-Hermite bar,
  so its frequencies must equal those of these textbook matrices on the same mesh.
  Their bending error is ~ (beta h)^4 / 1440 (1.5e-4 for mode 4 on 16 elements).

Section: L = 2 m, 0.1 m x 0.1 m steel (L/r = 69), so the first axial mode (4046 rad/s)
falls between bending modes 3 and 4 and five modes contain four bending and one axial.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq

import ancf_model as am

DATA = Path(__file__).parent / "data"
STRAINS = ("elastic-line", "green")

LENGTH = 2.0
SIDE = 0.1
AREA = SIDE**2
SECOND_MOMENT = SIDE**4 / 12.0
YOUNG = 2.07e11
DENSITY = 7800.0


def beta_l():
    """beta_n L, n = 1..4, from the data file."""
    return np.loadtxt(DATA / "cantilever_frequencies.csv", delimiter=",", comments="#")[:, 1]


def bending_exact():
    return beta_l()**2 * np.sqrt(YOUNG * SECOND_MOMENT / (DENSITY * AREA * LENGTH**4))


AXIAL_EXACT = np.pi / (2 * LENGTH) * np.sqrt(YOUNG / DENSITY)


def cantilever(n_elements=16, strain="elastic-line"):
    return am.straight_beam("beam2d", length=LENGTH, n_elements=n_elements,
                            youngs_modulus=YOUNG, density=DENSITY, area=AREA,
                            second_moment=SECOND_MOMENT, root="clamped", strain=strain)


def split_modes(model, n_modes=5):
    """(bending omegas, bending shapes, axial omegas) classified by the mode shapes.

    A bending mode moves the nodes across the beam (y), an axial mode along it (x).
    """
    omega, shapes = am.eigen_modes(model, n_modes=n_modes)
    along = np.linalg.norm(shapes[:, :, 0], axis=1)
    across = np.linalg.norm(shapes[:, :, 1], axis=1)
    axial = along > across
    return omega[~axial], shapes[~axial], omega[axial]


def hermite_fe(n_elements):
    """Frequencies [rad/s] of the classical Hermite beam + cubic-Hermite bar (clamped).

    Bending DOFs (v, v') per node; bar DOFs (u, u') per node, u' free at the clamp.
    """
    h = LENGTH / n_elements
    mass = DENSITY * AREA * h / 420 * np.array(
        [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
         [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    bend = YOUNG * SECOND_MOMENT / h**3 * np.array(
        [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
         [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    bar = YOUNG * AREA / (30 * h) * np.array(
        [[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
         [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]])
    n = 2 * (n_elements + 1)
    big_m, big_kb, big_ka = (np.zeros((n, n)) for _ in range(3))
    for e in range(n_elements):
        s = slice(2 * e, 2 * e + 4)
        big_m[s, s] += mass
        big_kb[s, s] += bend
        big_ka[s, s] += bar
    w_bend = np.sqrt(sla.eigh(big_kb[2:, 2:], big_m[2:, 2:], eigvals_only=True))
    w_axial = np.sqrt(sla.eigh(big_ka[1:, 1:], big_m[1:, 1:], eigvals_only=True))
    return w_bend, w_axial


def test_beta_table_are_roots_of_frequency_equation():
    for i, value in enumerate(beta_l()):
        root = brentq(lambda x: np.cos(x) * np.cosh(x) + 1.0, (i + 0.3) * np.pi,
                      (i + 0.8) * np.pi, xtol=1e-14)
        assert value == pytest.approx(root, abs=1e-8)  # the table has 8 decimals


@pytest.mark.parametrize("strain", STRAINS)
def test_bending_frequencies_analytic(strain):
    bend, _, axial = split_modes(cantilever(16, strain))
    assert bend.size == 4 and axial.size == 1
    err = bend / bending_exact() - 1.0
    # Modes 1-3: 1e-4 (issue). Mode 4: the exact Euler-Bernoulli Hermite element on
    # 16 elements is 1.51e-4 high ((beta h)^4/1440), so 1e-4 is unattainable; 2e-4
    # still rejects any element error beyond the classical one. Mode 4 is checked at
    # 1e-4 on 24 elements below.
    tol = np.array([1e-4, 1e-4, 1e-4, 2e-4])
    assert np.all(np.abs(err) < tol), err


def test_bending_frequencies_analytic_fine_mesh():
    bend, _, _ = split_modes(cantilever(24))
    err = bend / bending_exact() - 1.0
    # Classical error on 24 elements is <= 3.0e-5; the 1e-4 applies.
    assert np.all(np.abs(err) < 1e-4), err


@pytest.mark.parametrize("strain", STRAINS)
def test_axial_frequency_analytic(strain):
    _, _, axial = split_modes(cantilever(16, strain))
    # 1e-4 (issue); the cubic bar element with a free root stretch is within 1e-11.
    assert axial[0] / AXIAL_EXACT - 1.0 == pytest.approx(0.0, abs=1e-4)


@pytest.mark.parametrize("n_elements", [4, 16])
def test_frequencies_equal_classical_hermite_fe(n_elements):
    bend, _, axial = split_modes(cantilever(n_elements), n_modes=8)
    w_bend, w_axial = hermite_fe(n_elements)
    # Same discrete problem solved by two codes: equal to eigen-solver round-off
    # (~1e-9 for mode 1, whose eigenvalue is 1e-10 of the largest one); 1e-8.
    np.testing.assert_allclose(bend, w_bend[:bend.size], rtol=1e-8)
    np.testing.assert_allclose(axial, w_axial[:axial.size], rtol=1e-8)


def test_bending_convergence_rate():
    exact = bending_exact()
    n_list = np.array([8, 16, 32])
    errors = np.array([split_modes(cantilever(n))[0][:4] / exact - 1.0 for n in n_list])
    for mode in (1, 2, 3):  # mode 1 at 32 elements (1e-8) is near solver round-off
        slope = np.polyfit(np.log(n_list), np.log(errors[:, mode]), 1)[0]
        # Cubic Hermite frequencies converge as h^4 (pre-asymptotic slope 3.9 for
        # mode 4 at n = 8); +-0.3 distinguishes order 4 from orders 3 and 5.
        assert -4.3 < slope < -3.7, (mode, slope)
    assert np.all(errors > 0)  # consistent mass: Rayleigh-Ritz upper bounds


def test_natural_frequencies_are_those_of_the_free_vibration():
    """The time integrator, released from a static deflection, vibrates at the
    eigen-solver's frequencies: y_tip(t) = sum_n a_n cos(omega_n t) + c."""
    model = cantilever(8)
    omega = am.natural_frequencies(model, n_modes=5)
    shapes = am.eigen_modes(model, n_modes=5).shapes
    assert shapes.shape == (5, model.n_nodes, 2) and np.all(np.diff(omega) > 0)
    load = 1e-4 * YOUNG * SECOND_MOMENT / LENGTH**2  # linear: lam = 1e-4
    st = am.solve_static(model, forces={-1: (0.0, -load)})
    period = 2 * np.pi / omega[0]
    sim = am.simulate(model, t_end=3 * period, dt=period / 1000, q0=st.q, rho_inf=1.0)
    assert sim.success, sim.message

    def misfit(w):
        basis = np.column_stack((np.cos(np.outer(sim.t, w)), np.ones_like(sim.t)))
        coef = np.linalg.lstsq(basis, sim.tip[:, 1], rcond=None)[0]
        return np.max(np.abs(basis @ coef - sim.tip[:, 1])) / np.max(np.abs(sim.tip[:, 1]))
    # measured 2.5e-3 (2026-12-16): the trapezoidal period error (omega h)^2 / 12 of
    # modes 2-5 and the modes above 5; omega_1 off by 1e-4 gives 3.8e-3, by 1e-3
    # gives 1.8e-2, so 3.2e-3 tests omega_1 to about 1e-4
    assert misfit(omega) < 3.2e-3
    assert misfit(omega * np.array([1.001, 1, 1, 1, 1])) > 3.2e-3  # the check can fail


def analytic_mode(n, x):
    b = beta_l()[n] / LENGTH
    s = ((np.cosh(b * LENGTH) + np.cos(b * LENGTH))
         / (np.sinh(b * LENGTH) + np.sin(b * LENGTH)))
    return np.cosh(b * x) - np.cos(b * x) - s * (np.sinh(b * x) - np.sin(b * x))


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_bending_mode_shapes_analytic(mode):
    model = cantilever(16)
    _, shapes, _ = split_modes(model)
    x = np.linspace(0.0, LENGTH, model.n_nodes)
    ref = analytic_mode(mode, x)
    got = shapes[mode, :, 1] * ref[-1] / shapes[mode, -1, 1]  # same tip amplitude
    # Nodal mode-shape error of the classical Hermite element on 16 elements is
    # 1e-10, 3e-8, 7e-7 of the tip amplitude for modes 1-3 (textbook matrices above);
    # 1e-5 keeps a margin of 14 for mode 3 and rejects any wrong shape.
    assert np.max(np.abs(got - ref)) < 1e-5 * abs(ref[-1])
    assert np.max(np.abs(shapes[mode, :, 0])) < 1e-8 * np.max(np.abs(shapes[mode, :, 1]))


@pytest.mark.parametrize("n_elements", [8, 200])  # dense path; 200 has a large tau
def test_free_free_beam_rigid_modes_are_zero(n_elements):
    """A free beam has 3 planar rigid-body modes (omega exactly 0, not the root of their
    round-off) and then the free-free bending mode (beta L = 4.73004074, Blevins 1979)."""
    E, rho, L, A, I = 2.07e11, 7800.0, 2.0, 0.01, 0.1**4 / 12
    model = am.straight_beam("beam2d", length=L, n_elements=n_elements, youngs_modulus=E,
                             density=rho, area=A, second_moment=I, root="free")
    result = am.eigen_modes(model, n_modes=4)
    assert np.all(result.omega[:3] == 0.0) and result.stable
    exact = 4.73004074**2 * np.sqrt(E * I / (rho * A * L**4))
    # cubic Hermite elements converge like h^4: 8 elements are within 1e-5 here
    assert result.omega[3] == pytest.approx(exact, rel=1e-4)
