"""Kelvin-Voigt damping of plates (``damping=mu`` [s] on the strain rates).

References: complex-step derivatives of the damping force in the velocities
(the analytic damping matrix), rigid motion (no strain rate, no force), the
linear theory of a stiffness-proportional damper (``C = mu K`` at the flat
reference, so mode ``i`` decays with the damping ratio ``zeta_i = mu omega_i / 2``),
and the energy balance (energy lost = work of the damping forces).
"""
import numpy as np
import pytest
import scipy.linalg as la

import ancf_model as am
from ancf_model import assembly, system

EDGES = ("left", "right", "bottom", "top")


def small(element, damping=0.01, **kw):
    return am.rectangular_plate(element, length=0.6, width=0.3, thickness=0.02, nx=2, ny=2,
                                youngs_modulus=1e7, poisson_ratio=0.3, density=1000.0,
                                damping=damping, **kw)


def damping_force(model, q, v):
    return assembly.scatter(model, assembly.damping_kernels(model, q, v)[0])


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27"])
def test_damping_matrix_matches_complex_step_and_vanishes_for_rigid_rates(element):
    model = small(element)
    rng = np.random.default_rng(4)
    q = model.q0 + 0.05 * rng.standard_normal(model.n_dof)
    v = rng.standard_normal(model.n_dof)
    fe, ce = assembly.damping_kernels(model, q, v, matrix=True)
    c = assembly.full_csr(model, ce).toarray()
    h = 1e-30
    for j in rng.choice(model.n_dof, 12, replace=False):
        dv = np.zeros(model.n_dof, dtype=complex)
        dv[j] = 1j * h
        # complex step: no subtraction, exact to round-off of the O(|C|) entries
        np.testing.assert_allclose(damping_force(model, q, v + dv).imag / h, c[:, j],
                                   rtol=0, atol=1e-12 * np.abs(c).max())
    # Q_d = C(q) v (linear in the rates) and C symmetric: round-off
    np.testing.assert_allclose(assembly.scatter(model, fe), c @ v, rtol=0,
                               atol=1e-12 * np.abs(c @ v).max())
    np.testing.assert_allclose(c, c.T, rtol=0, atol=1e-12 * np.abs(c).max())
    # a rigid rate (translation + rotation w x r of every nodal vector) at the deformed q
    # changes no strain: no force, to round-off of the O(|C| |v|) terms
    w = np.array([0.3, -1.1, 0.7])
    rows = q.reshape(model.n_nodes, -1, 3)
    rigid = np.cross(w, rows)
    rigid[:, 0] += (0.5, 2.0, -1.0)
    f = damping_force(model, q, rigid.ravel())
    assert np.abs(f).max() < 1e-12 * np.abs(c).max() * np.abs(rigid).max()


@pytest.mark.parametrize("element", ["plate48", "triangle27"])
def test_damping_matrix_at_the_flat_reference_is_mu_times_the_stiffness(element):
    """The basis of the modal damping ratio: at a stress-free reference the strains
    vanish, so K = int (grad c^T D_m grad c + grad k^T D_b grad k) dA and C = mu K."""
    model = small(element, damping=0.02)
    k = assembly.full_csr(model, system.stiffness_blocks(model, model.q0)).toarray()
    c = assembly.full_csr(model, system.damping_blocks(model, model.q0)).toarray()
    np.testing.assert_allclose(c, 0.02 * k, rtol=0, atol=1e-13 * np.abs(c).max())  # round-off


def modal_response(model, z0, p, mass, t_end, h):
    integ = am.GeneralizedAlpha(model, h_max=h, q0=model.q0 + model.lift(z0))
    z_ref = model.project(model.q0)
    t, eta = [0.0], [p @ mass @ z0]
    for k in range(1, int(round(t_end / h)) + 1):
        assert integ.step_to(k * h), integ.message
        t.append(integ.t)
        eta.append(p @ mass @ (model.project(integ.state.q) - z_ref))
    return np.array(t), np.array(eta)


def peaks(t, x):
    """Times and values of the extrema of |x| by parabolic interpolation."""
    out = []
    for i in range(1, len(x) - 1):
        a, b, c = abs(x[i - 1]), abs(x[i]), abs(x[i + 1])
        if b >= a and b > c:
            d = 0.5 * (a - c) / (a - 2 * b + c)
            out.append((t[i] + d * (t[1] - t[0]), b - 0.25 * (a - c) * d))
    return np.array(out).T


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
def test_a_damped_mode_decays_at_the_rate_of_linear_theory():
    """Simply supported steel square, released from rest in its first mode (amplitude
    h / 100: linear).  C = mu K, so the mode is a damped oscillator with
    zeta = mu omega / 2 (omega of the discrete model): the envelope decays as
    exp(-zeta omega t) and the half period is pi / (omega sqrt(1 - zeta^2)).
    ``GeneralizedAlpha`` with rho_inf = 1 is the trapezoidal rule on a linear system:
    the decay rate and frequency of its solution are those of z = (1 + s h / 2) /
    (1 - s h / 2) per step with s = -zeta omega + i omega_d, checked to the peak
    interpolation's accuracy; the continuous theory to that rule's O((omega h)^2)."""
    mu = 1e-4
    model = am.rectangular_plate("plate36", length=1.0, width=1.0, thickness=0.01, nx=2,
                                 ny=2, youngs_modulus=2.1e11, poisson_ratio=0.3,
                                 density=7800.0, damping=mu,
                                 supports={e: "simply-supported" for e in EDGES})
    k = assembly.reduced_csr(model, system.stiffness_blocks(model, model.q0)).toarray()
    mass = assembly.reduced_csr(model, system.mass_blocks(model)).toarray()
    lam, phi = la.eigh(k, mass)
    omega, p = np.sqrt(lam[0]), phi[:, 0]
    zeta = mu * omega / 2.0                          # 0.014 here
    z0 = p * 1e-4 / np.abs(model.lift(p)).max()
    period = 2 * np.pi / omega
    h = period / 60
    t, eta = modal_response(model, z0, p, mass, 3 * period, h)
    tp, ap = peaks(t, eta)
    sigma = -np.polyfit(tp, np.log(ap), 1)[0]
    half = np.mean(np.diff(tp))
    s = complex(-zeta * omega, omega * np.sqrt(1 - zeta**2))
    z = np.log((1 + s * h / 2) / (1 - s * h / 2)) / h  # the rule's exact decay and frequency
    # against the discrete (trapezoidal) solution: parabolic peak interpolation at 60
    # steps per period and the O((w/h)^2) ~ 1e-4 membrane nonlinearity; measured 1.3e-6
    # (decay) and 5e-6 (half period)
    assert sigma == pytest.approx(-z.real, rel=1e-4)
    assert half == pytest.approx(np.pi / z.imag, rel=1e-4)
    # against the continuous theory: the trapezoidal rule's O((omega h)^2) errors,
    # measured 2.7e-3 (decay) and 9e-4 (half period, (omega h)^2 / 12)
    assert sigma == pytest.approx(zeta * omega, rel=5e-3)
    assert half == pytest.approx(np.pi / (omega * np.sqrt(1 - zeta**2)), rel=2e-3)


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
def test_the_energy_lost_is_the_work_of_the_damping_forces():
    """A soft plate hanging from a pinned corner swings and bends under gravity, with
    large rotations and strain rates.  The damping power v . Q_d(q, v), integrated over
    the run by the trapezoidal rule, must equal the loss of T + U + V."""
    model = am.rectangular_plate("plate48", length=0.6, width=0.3, thickness=0.01, nx=2,
                                 ny=2, youngs_modulus=1e6, poisson_ratio=0.3, density=7810.0,
                                 supports={0: "pinned"}, damping=1e-2)
    h = 2e-3
    integ = am.GeneralizedAlpha(model, h_max=h, gravity=(0.0, 0.0, -9.81))

    def total():
        e = integ.energies()
        return e["kinetic"] + e["strain"] + e["potential"] - e["work"]

    def power():
        s = integ.state
        return float(s.v @ damping_force(model, s.q, s.v))

    e0, p_prev, dissipated = total(), power(), 0.0
    for k in range(1, 101):
        assert integ.step_to(k * h), integ.message
        p_now = power()
        dissipated += 0.5 * h * (p_prev + p_now)
        p_prev = p_now
    loss = e0 - total()
    assert dissipated > 0.1 * integ.energies()["strain"]  # the damper does matter
    # rho_inf = 1 dissipates nothing itself; the scheme's and the trapezoidal quadrature's
    # O(h^2) errors remain: measured 2.6e-3 of the dissipated energy (6.6e-4 at h / 2)
    assert loss == pytest.approx(dissipated, rel=1e-2)
