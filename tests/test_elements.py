"""Element-level properties (REFERENCE.md section 1, "Properties every element must show").

References: rigid-body invariance and the constant mass matrix of ANCF
(Dmitrochenko 2008, doi:10.1016/j.cam.2006.04.063); derivatives checked by
complex-step differentiation (Squire & Trapp, SIAM Rev. 40 (1998) 110),
which has no subtractive cancellation, so agreement to ~1e-12 is expected.
"""
import numpy as np
import pytest

import ancf_model as am
from ancf_model import assembly
from ancf_model.loads import torque_force, torque_stiffness

# the curved beam3d cases check element properties, not the (documented,
# warned) missing out-of-plane stiffness: see tests/test_curved3d.py
pytestmark = pytest.mark.filterwarnings("ignore::ancf_model.CurvedReferenceWarning")

CASES = [(el, strain, curved) for el in ("beam2d", "beam3d")
         for strain in ("elastic-line", "green") for curved in (False, True)]


def make(element, strain, curved, n=4, **kw):
    dim = 2 if element == "beam2d" else 3
    mat = dict(youngs_modulus=2.0e3, density=3.0, area=0.5, second_moment=0.07, strain=strain)
    mat.update(kw)
    if not curved:
        return am.straight_beam(element, length=1.7, n_elements=n, **mat)
    th = np.linspace(0.0, 0.8 * np.pi, n + 1)
    pos, slo = np.zeros((n + 1, dim)), np.zeros((n + 1, dim))
    pos[:, 0], pos[:, 1] = np.sin(th), 1.0 - np.cos(th)
    slo[:, 0], slo[:, 1] = np.cos(th), np.sin(th)
    return am.beam_from_nodes(element, pos, slo, **mat)


def rotation(dim, rng):
    a, _ = np.linalg.qr(rng.standard_normal((dim, dim)))
    if np.linalg.det(a) < 0:  # a proper rotation, not a reflection
        a[:, 0] = -a[:, 0]
    return a


def rigidly_moved(model, rng):
    rot = rotation(model.dim, rng)
    pos, slo = model.nodal(model.q0)
    shift = rng.standard_normal(model.dim)
    return np.stack((pos @ rot.T + shift, slo @ rot.T), axis=1).ravel()


def complex_step_jacobian(fun, x, h=1e-30):
    cols = [fun(x + 1j * h * e).imag / h for e in np.eye(x.size)]
    return np.array(cols).T


@pytest.mark.parametrize("element,strain,curved", CASES)
def test_rigid_motion_gives_no_force_and_no_energy(element, strain, curved):
    model = make(element, strain, curved)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rigidly_moved(model, rng)
        f = assembly.internal_force(model, q)
        # forces scale with EA = 1e3 N; 1e-9 N is round-off of sums of O(EA) terms
        assert np.max(np.abs(f)) < 1e-9
        # energy: O(EA * eps^2 * L) with eps ~ 1e-16 -> far below 1e-12 J
        assert abs(assembly.strain_energy(model, q)) < 1e-12


@pytest.mark.parametrize("element,strain,curved", CASES)
def test_force_is_energy_gradient_and_tangent_is_force_jacobian(element, strain, curved):
    model = make(element, strain, curved, n=3)
    q = model.q0 + 0.15 * np.random.default_rng(2).standard_normal(model.n_dof)
    energy = lambda x: np.sum(assembly.element_kernels(model, x, 0)[0])  # noqa: E731
    force = lambda x: assembly.internal_force(model, x)  # noqa: E731
    f = force(q)
    k = assembly.full_csr(model, assembly.element_kernels(model, q, 2)[2]).toarray()
    grad = np.array([energy(q + 1e-30j * e).imag / 1e-30 for e in np.eye(q.size)])
    # complex step is exact to round-off; 1e-10 relative leaves margin for sums
    np.testing.assert_allclose(f, grad, rtol=0, atol=1e-10 * np.max(np.abs(f)))
    np.testing.assert_allclose(k, complex_step_jacobian(force, q), rtol=0,
                               atol=1e-10 * np.max(np.abs(k)))
    # the bound (1e-6 relative) also holds against central differences
    h = 1e-6
    fd = np.array([(force(q + h * e) - force(q - h * e)) / (2 * h) for e in np.eye(q.size)]).T
    assert np.max(np.abs(k - fd)) <= 1e-6 * np.max(np.abs(k))


@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_damping_force_is_linear_in_rates_with_the_assembled_matrix(element):
    model = make(element, "elastic-line", True, damping=0.01)
    rng = np.random.default_rng(3)
    q = model.q0 + 0.1 * rng.standard_normal(model.n_dof)
    v = rng.standard_normal(model.n_dof)
    fe, ce = assembly.damping_kernels(model, q, v, matrix=True)
    c = assembly.full_csr(model, ce).toarray()
    # Q_d = C(q) v exactly (linear in v); 1e-12 relative is round-off
    np.testing.assert_allclose(assembly.scatter(model, fe), c @ v, rtol=0,
                               atol=1e-12 * np.max(np.abs(c @ v)))
    np.testing.assert_allclose(c, c.T, rtol=0, atol=1e-12 * np.max(np.abs(c)))
    # a rigid translation rate of a straight beam causes no damping force
    straight = make(element, "elastic-line", False, damping=0.01)
    vt = np.zeros(straight.n_dof)
    vt.reshape(straight.n_nodes, 2, straight.dim)[:, 0] = rng.standard_normal(straight.dim)
    f_t = assembly.scatter(straight, assembly.damping_kernels(straight, straight.q0, vt)[0])
    assert np.max(np.abs(f_t)) < 1e-12


@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_mass_matrix_is_spd_and_sums_to_the_total_mass(element):
    model = make(element, "elastic-line", True)
    m = model.mass_matrix.toarray()
    np.testing.assert_allclose(m, m.T, rtol=0, atol=0)
    assert np.min(np.linalg.eigvalsh(m)) > 0
    # a unit translation u: u^T M u = total mass (exact up to round-off)
    for axis in range(model.dim):
        u = np.zeros(model.n_dof)
        u.reshape(model.n_nodes, 2, model.dim)[:, 0, axis] = 1.0
        assert u @ m @ u == pytest.approx(model.mass, rel=1e-13)


@pytest.mark.parametrize("element", ["beam2d", "beam3d"])
def test_gravity_force_sums_to_weight(element):
    model = make(element, "green", True)
    g = np.arange(1.0, model.dim + 1.0)
    qg = model.gravity_force(g).reshape(model.n_nodes, 2, model.dim)
    np.testing.assert_allclose(qg[:, 0].sum(axis=0), model.mass * g, rtol=1e-13)


def test_curved_arc_lengths_converge_to_the_circle_at_fourth_order():
    ns = np.array([4, 8, 16, 32])
    err = [abs(make("beam2d", "elastic-line", True, n=n).length - 0.8 * np.pi) for n in ns]
    rate = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    # cubic Hermite interpolation of a circle: arc-length error O(h^4)
    assert rate == pytest.approx(4.0, abs=0.2)


@pytest.mark.parametrize("dim", [2, 3])
def test_torque_stiffness_is_the_derivative_of_the_torque_force(dim):
    element = "beam2d" if dim == 2 else "beam3d"
    model = make(element, "elastic-line", False, n=2)
    rng = np.random.default_rng(4)
    torques = rng.standard_normal(model.n_nodes) if dim == 2 \
        else rng.standard_normal((model.n_nodes, 3))
    q = model.q0 + 0.2 * rng.standard_normal(model.n_dof)
    jac = np.zeros((model.n_dof, model.n_dof))
    for idx, block in torque_stiffness(model, q, torques):
        jac[np.ix_(idx, idx)] += block
    ref = complex_step_jacobian(lambda x: torque_force(model, x, torques), q)
    np.testing.assert_allclose(jac, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("element,strain,curved", CASES)
def test_time_loop_kernel_equals_mass_matrix_plus_internal_force(element, strain, curved):
    """The fused hot-path kernel (complex arithmetic in 2D, quadrature mass) must
    equal M a + dU/dq from the generic kernels and the analytic mass matrix."""
    model = make(element, strain, curved, n=5)
    rng = np.random.default_rng(5)
    q = model.q0 + 0.1 * rng.standard_normal(model.n_dof)
    acc = rng.standard_normal(model.n_dof)
    fused = assembly.inertia_and_internal_force(model, q, acc)
    reference = model.mass_matrix @ acc + assembly.internal_force(model, q)
    # same sums in another order: round-off only (5-point Gauss is exact for S^T S)
    np.testing.assert_allclose(fused, reference, rtol=0, atol=1e-13 * np.max(np.abs(reference)))


@pytest.mark.parametrize("direction", [(1.0, 1.0, 0.0), (1.0, 0.0, 1.0), (0.3, -0.5, 0.8)])
def test_straight_3d_beams_off_the_axes_are_stress_free_and_finite(direction):
    """Regression: round-off in |k0|^2 of a straight reference once gave NaN."""
    model = am.straight_beam("beam3d", length=1.3, n_elements=7, youngs_modulus=1e9,
                             density=1e3, area=1e-4, second_moment=1e-9,
                             direction=direction)
    assert np.all(model.k0 == 0.0)
    q = model.q0 + 1e-3 * np.random.default_rng(6).standard_normal(model.n_dof)
    e, f, k = assembly.element_kernels(model, q, 2)
    assert np.all(np.isfinite(e)) and np.all(np.isfinite(f)) and np.all(np.isfinite(k))
    # strain of a straight reference is round-off (~1e-16): energy ~ EA L 1e-32 J
    assert abs(assembly.strain_energy(model, model.q0)) < 1e-25
