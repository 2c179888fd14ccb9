"""Singular starts and the stability of static equilibria (issue 6).

A pinned beam at zero load has a free rotation about the pin: its tangent
at the reference is exactly singular.  Before the regularised start, the
very flexible pendulum hanging under gravity failed for every n with the
Green strain ("tangent is singular" for n = 14, "Newton iterations diverge"
for the others) and converged to random folded or upright states with the
elastic-line strain (measured 2026-12-16).
"""
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.integrate import quad
from scipy.optimize import brentq

import ancf_model as am
from ancf_model.solvers import stability
from ancf_model.solvers.linear import band_to_dense

# Berzeri & Shabana's very flexible pendulum (REFERENCE.md section 4)
L, E, RHO, A, I, G = 1.2, 0.7e6, 5540.0, 0.0018, 1.215e-8, 9.81
PEND = dict(length=L, youngs_modulus=E, density=RHO, area=A, second_moment=I)


def _hanging_length(strain):
    """Length of a bar hanging under its own weight (independent 1D solution).

    The tension at arc length s is N = rho A g (L - s).  Elastic line:
    stretch 1 + N/EA, so L (1 + rho g L / 2E).  Green: N = EA (l^2 - 1) l / 2
    solved for the stretch l at each s and integrated.
    """
    if strain == "elastic-line":
        return L + RHO * G * L * L / (2.0 * E)

    def stretch(s):
        n = RHO * G * (L - s) / E
        return brentq(lambda x: 0.5 * x * (x * x - 1.0) - n, 0.5, 2.0, xtol=1e-15)
    return quad(stretch, 0.0, L, epsabs=1e-13)[0]


@pytest.mark.parametrize("strain", ["green", "elastic-line"])
@pytest.mark.parametrize("n", [2, 14])
def test_pinned_beam_hangs_from_a_singular_start(strain, n):
    model = am.straight_beam("beam2d", n_elements=n, root="pinned", strain=strain, **PEND)
    st = am.solve_static(model, gravity=(0.0, -G))
    assert st.success, st.message
    assert st.stable
    # hanging straight down: x of the tip is round-off of the tip's size
    assert abs(st.tip[0]) < 1e-9 * L
    # the elastic-line stretch is linear in s, which cubic Hermite elements
    # represent exactly (measured 0 and 2e-16 L); Green's is not
    # (measured 4.2e-10 L at n = 2)
    tol = 1e-12 if strain == "elastic-line" else 2e-9
    assert abs(-st.tip[1] - _hanging_length(strain)) < tol * L


@pytest.mark.parametrize("strain", ["green", "elastic-line"])
@pytest.mark.parametrize("n", [2, 14])
def test_stiff_steel_bar_hangs_from_a_singular_start(n, strain):
    steel = dict(length=2.0, youngs_modulus=2.07e11, density=7800.0, area=0.01,
                 second_moment=0.1**4 / 12)
    model = am.straight_beam("beam2d", n_elements=n, root="pinned", strain=strain, **steel)
    # Green: about 40 Newton iterations to swing the stiff bar down (measured
    # 2026-12-16), more than the default max_iter = 30 (which fails as a status)
    st = am.solve_static(model, gravity=(0.0, -G), max_iter=30 if strain != "green" else 60)
    assert st.success and st.stable, st.message
    # elastic line: length L (1 + rho g L / 2E), exact for the elements; Green
    # differs by O(strain^2) = 1e-14; 1e-12 L allows the round-off of EA = 2e9 N
    assert st.tip[0] == pytest.approx(0.0, abs=1e-9 * 2.0)
    assert -st.tip[1] == pytest.approx(2.0 * (1 + 7800.0 * G * 2.0 / (2 * 2.07e11)), abs=2e-12)


def _upright(model):
    """The reference rotated by +90 degrees about the pin."""
    q = model.q0.reshape(-1, 2, 2)
    return np.stack((-q[..., 1], q[..., 0]), axis=-1).ravel()


def test_inverted_pendulum_is_an_unstable_equilibrium():
    model = am.straight_beam("beam2d", n_elements=4, root="pinned", **PEND)
    st = am.solve_static(model, gravity=(0.0, -G), q_start=_upright(model))
    # an exactly upright start keeps x = 0: the solver finds the compressed
    # column, an equilibrium, and reports that it is unstable
    assert st.success, st.message
    assert not st.stable
    # compression by self-weight, linear in s: exact for the elements
    assert st.tip[1] == pytest.approx(L - RHO * G * L * L / (2.0 * E), abs=1e-12 * L)


def test_clamped_beam_without_load_is_stable_and_free_beam_neutral():
    clamped = am.straight_beam("beam2d", n_elements=3, **PEND)
    assert am.solve_static(clamped).stable
    free = am.straight_beam("beam2d", n_elements=3, root="free", **PEND)
    st = am.solve_static(free, forces={-1: (1.0, 0.0)}, n_increments=1)
    # rigid-body modes are neutral, not unstable; but a free beam under a
    # net force has no equilibrium: the solve must fail as a status
    assert not st.success and "no static equilibrium" in st.message
    assert am.solve_static(free).stable


def _banded_pencil(n=12, u=3, seed=1):
    rng = np.random.default_rng(seed)
    k = np.zeros((n, n))
    for d in range(u + 1):
        v = rng.normal(size=n - d)
        k += np.diag(v, d) + (np.diag(v, -d) if d else 0.0)
    m = np.eye(n) * 4.0 + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)
    return k, m


def test_band_storage_round_trip():
    k, _ = _banded_pencil()
    ab = stability.band(sp.csr_matrix(k), 3)
    assert np.array_equal(band_to_dense(ab), k)


def test_exceeds_agrees_with_the_dense_eigenvalues():
    k, m = _banded_pencil()
    lam = sla.eigh(k, m, eigvals_only=True)
    kb, mb = stability.band(sp.csr_matrix(k), 3), stability.band(sp.csr_matrix(m), 3)
    # shifts just below and above the lowest eigenvalue (1e-9 relative:
    # far above the round-off of a 12 x 12 Cholesky)
    below, above = lam[0] - 1e-9 * abs(lam[0]), lam[0] + 1e-9 * abs(lam[0])
    assert stability.exceeds(kb, mb, below)
    assert not stability.exceeds(kb, mb, above)
    assert stability.zero_modes(sp.csr_matrix(k - lam[0] * m), sp.csr_matrix(m), 1e-9) == 1


# a slender steel column, clamped at x = 0, compressed by a tip force along -x
COL_L, COL_E, COL_B = 2.0, 2.07e11, 0.02
COLUMN = dict(length=COL_L, n_elements=16, youngs_modulus=COL_E, density=7800.0,
              area=COL_B**2, second_moment=COL_B**4 / 12)
P_CR = np.pi**2 * COL_E * COL_B**4 / 12 / (4 * COL_L**2)  # Euler, clamped-free [N]


def _compressed(model, factor):
    st = am.solve_static(model, forces={-1: (-factor * P_CR, 0.0)})
    assert st.success, st.message
    return st, am.eigen_modes(model, 2, about=st)


@pytest.mark.parametrize("factor", [0.5, 0.99, 1.01, 1.5])
def test_column_is_reported_unstable_beyond_the_euler_load(factor):
    model = am.straight_beam("beam2d", **COLUMN)
    st, modes = _compressed(model, factor)
    omega, shapes = modes  # still unpacks as (omega, shapes)
    assert shapes.shape == (2, model.n_nodes, 2)
    assert modes.stable == st.stable == (factor < 1.0)
    if factor < 1.0:
        assert np.all(np.isfinite(omega)) and omega[0] > 0.0
    else:  # an unstable mode has no real frequency: nan, not a rigid-body 0
        assert np.isnan(omega[0]) and modes.omega_squared[0] < 0.0
        assert np.isfinite(omega[1])
    # omega_1^2 (P) ~ omega_1^2 (0) (1 - P / P_cr) is a one-mode (Rayleigh)
    # estimate; measured deviation 0.020 at 0.5 and 0.071 at 1.5 P_cr
    w0 = am.eigen_modes(model, 1).omega_squared[0]
    assert modes.omega_squared[0] / w0 == pytest.approx(1.0 - factor, abs=0.1)


def test_first_omega_squared_crosses_zero_at_the_euler_load():
    model = am.straight_beam("beam2d", **COLUMN)
    lo, hi = 0.999, 1.001
    w_lo = _compressed(model, lo)[1].omega_squared[0]
    w_hi = _compressed(model, hi)[1].omega_squared[0]
    assert w_lo > 0.0 > w_hi
    crossing = lo + (hi - lo) * w_lo / (w_lo - w_hi)
    # the discrete extensible column buckles at Euler's load up to the
    # shortening P/EA ~ 2e-5 and the h^4 element error (measured crossing
    # 1.00002 P_cr); 1e-4
    assert crossing == pytest.approx(1.0, abs=1e-4)
