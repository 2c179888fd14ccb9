"""The compiled iteration matrix and band Cholesky (ancf_model.jit.kernels) against
their references: scipy's LAPACK band Cholesky and the numpy path's assembly
(:meth:`GeneralizedAlpha._iteration_factor`), whose tangent is checked against
complex steps in tests/test_tangent*.py.
"""
import numpy as np
import pytest
import scipy.linalg as sla

import ancf_model as am
from ancf_model.solvers import dynamics, linear

pytest.importorskip("numba")
from ancf_model.jit import kernel_package  # noqa: E402 (after the skip: imports numba)

#: the compiled sums run in another order than numpy's einsum/BLAS: round-off of a few
#: ulps of the largest entry; 1e-12 of it is far above that and far below any wrong
#: term (a missing term of the law changes entries by >= 1e-6 of the largest)
RTOL = 1e-12


def _band(a, u):
    """LAPACK upper band storage (u + 1, n) of a dense symmetric matrix."""
    n = a.shape[0]
    ab = np.zeros((u + 1, n))
    for k in range(u + 1):
        ab[u - k, k:] = np.diagonal(a, k)
    return ab


@pytest.mark.parametrize("u", [7, 11, 5])  # the beams' bands (compiled literals), another
def test_band_cholesky_equals_lapack_and_refuses_an_indefinite_matrix(u):
    parts = kernel_package().parts
    rng = np.random.default_rng(3)
    n = 40
    a = rng.normal(size=(n, n)) * (np.abs(np.subtract.outer(range(n), range(n))) <= u)
    a = a + a.T
    a += np.diag(np.sum(np.abs(a), axis=1) + 1.0)  # diagonally dominant: SPD, band u
    ab = _band(a, u)
    ref = sla.cholesky_banded(ab, lower=False)
    c = ab.copy()
    assert parts.band_cholesky(c)
    # the same algorithm (dpbtf2's column order); scipy's BLAS may fuse multiply-adds:
    # rounding only (see RTOL)
    np.testing.assert_allclose(c, ref, rtol=0, atol=RTOL * np.max(np.abs(ref)))
    b = rng.normal(size=n)
    x = b.copy()
    w = np.zeros((2, n, u + 1))
    parts.solve_table(c, w)
    parts.band_solve(w, x)
    np.testing.assert_allclose(a @ x, b, rtol=0, atol=1e-12 * np.max(np.abs(b)))
    bad = ab.copy()
    bad[u, n // 2] = -1.0  # a negative diagonal entry: not positive definite
    assert lapack_info(bad) > 0 and not parts.band_cholesky(bad.copy())


def lapack_info(ab):
    return linear.lapack.dpbtrf(ab, lower=0)[1]


def _curved_with_parts(element):
    dim = 2 if element == "beam2d" else 3
    s = np.linspace(0.0, 0.5 * np.pi, 5)
    pos, slo = np.zeros((5, dim)), np.zeros((5, dim))
    pos[:, 0], pos[:, 1] = np.sin(s), 1.0 - np.cos(s)
    slo[:, 0], slo[:, 1] = np.cos(s), np.sin(s)
    parts = [am.PointMass("tip", 0.3), am.Spring(2, 500.0, damping=2.0),
             am.Spring("tip", 200.0, damping=1.0, anchor=1, rest_length=0.5),
             am.Spring(1, 80.0)]
    with pytest.warns(am.CurvedReferenceWarning) if dim == 3 else _Nothing():
        return am.beam_from_nodes(element, pos, slo, youngs_modulus=1e7, density=2000.0,
                                  area=1e-3, second_moment=1e-8, damping=1e-3,
                                  attachments=parts, root="clamped")


class _Nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _straight(element, strain):
    dim = 2 if element == "beam2d" else 3
    return am.straight_beam(element, length=1.2, n_elements=5, youngs_modulus=0.7e6,
                            density=5540.0, area=0.0018, second_moment=1.215e-8,
                            root="pinned", origin=np.zeros(dim), strain=strain)


CASES = [(e, s, False) for e in ("beam2d", "beam3d") for s in ("elastic-line", "green")]
CASES += [("beam2d", "elastic-line", True), ("beam3d", "green", True)]


@pytest.mark.parametrize("element, strain, curved", CASES)
def test_iteration_matrix_equals_the_numpy_assembly(element, strain, curved):
    model = _curved_with_parts(element) if curved else _straight(element, strain)
    stepper = am.GeneralizedAlpha(model, h_max=1e-3, rho_inf=0.7, jit=True)
    assert stepper.path == "numba"
    rng = np.random.default_rng(5)
    q = model.q0 + 0.05 * rng.normal(size=model.n_dof)  # a deformed, stretched state
    h = 2e-3
    ref = stepper._iteration_matrix(q, h, stepper.rho_inf)  # what the numpy path factors
    run = stepper._jit
    nodal = np.zeros_like(run.wk[2])
    nodal[:, :model.dim] = q.reshape(-1, model.dim)
    law = tuple(int(run.cfg[k]) for k in (0, 1, 3, 4, 6))
    fcfg = np.array([*dynamics.coefficients(stepper.rho_inf), 0.0, 0.0])
    ab = np.zeros_like(ref)
    assert kernel_package().tangent.iteration_matrix(law, fcfg, h, run.elem, run.prt,
                                                     run.tan, nodal, ab)
    assert stepper._damped == curved  # the damping matrix is part of the curved cases
    np.testing.assert_allclose(ab, ref, rtol=0, atol=RTOL * np.max(np.abs(ref)))


def test_a_matrix_that_is_not_positive_definite_takes_the_numpy_lu_alike():
    model = _straight("beam2d", "elastic-line")
    q0 = model.q0.reshape(-1, 2, 2).copy()
    q0[:, 0, 0] *= 0.5  # compressed to half its length: negative geometric stiffness
    q0[:, 1, :] *= 0.5
    probe = am.GeneralizedAlpha(model, h_max=1e-2, q0=q0.ravel(), jit=False)
    assert probe.step_to(1e-2)
    assert not probe._factor.cholesky  # this step size makes the matrix indefinite
    res = [am.simulate(model, 0.1, 1e-2, q0=q0.ravel(), jit=flag) for flag in (False, True)]
    assert [r.stats["path"] for r in res] == ["numpy", "numba"]
    assert res[0].success and res[1].success
    keys = ("n_steps", "n_newton", "n_factorizations", "n_rejected")
    assert {k: res[1].stats[k] for k in keys} == {k: res[0].stats[k] for k in keys}
    # the two paths to round-off (tests/test_jit.py's tolerance and its reasons)
    np.testing.assert_allclose(res[1].q, res[0].q, rtol=0,
                               atol=RTOL * np.max(np.abs(res[0].q)))


def test_the_beams_compiled_gauss_count_is_the_elements():
    # fused_force compiles the beams' Gauss count as a literal (unrolled loops) and keeps
    # a general branch for any other count: both give the same forces, so only this
    # check tells that the beams still run the fast branch
    from ancf_model.elements.base import N_GAUSS_AXIAL
    assert kernel_package().beams.N_GAUSS == N_GAUSS_AXIAL
    for element in ("beam2d", "beam3d"):
        model = am.straight_beam(element, n_elements=2, length=1.0, youngs_modulus=1e9,
                                 density=1e3, area=1e-4, second_moment=1e-9)
        assert model.element.n_gauss == N_GAUSS_AXIAL
