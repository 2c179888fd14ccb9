"""Sparse shift-invert eigen-analysis of large models equals the dense solve.

Reference: issue 6 ("sparse eigsh with shift-invert for eigen-analysis of
large models").  The sparse path is forced on small models (``MAX_DENSE``
lowered), where the dense ``eigh`` is accurate, and compared with it.
"""
import dataclasses

import numpy as np
import pytest

import ancf_model as am
from ancf_model.solvers import eigen

STEEL = dict(length=2.0, youngs_modulus=2.07e11, density=7800.0, area=0.01,
             second_moment=0.1**4 / 12)
#: dense eigh loses about eps * omega_max^2 / omega^2 of a low eigenvalue:
#: measured 3e-9 for mode 1 of 30 elements (omega_1^2 ~ 1e-10 omega_max^2); 1e-7
AGREE = 1e-7


def both(model, n_modes, about=None, monkeypatch=None):
    dense = am.eigen_modes(model, n_modes, about)
    monkeypatch.setattr(eigen, "MAX_DENSE", 1)
    sparse = am.eigen_modes(model, n_modes, about)
    monkeypatch.undo()
    return dense, sparse


@pytest.mark.parametrize("solver", ["banded", "sparse"])
def test_sparse_path_gives_the_cantilever_modes_of_the_dense_path(solver, monkeypatch):
    model = am.straight_beam("beam2d", n_elements=30, root="clamped", **STEEL)
    model = dataclasses.replace(model, linear_solver=solver)
    dense, sparse = both(model, 5, monkeypatch=monkeypatch)
    np.testing.assert_allclose(sparse.omega_squared, dense.omega_squared, rtol=AGREE)
    # the same mode shapes up to sign (each scaled to a largest entry of 1)
    sign = np.sign(np.sum(sparse.shapes * dense.shapes, axis=(1, 2)))
    np.testing.assert_allclose(sparse.shapes * sign[:, None, None], dense.shapes, atol=1e-6)
    assert sparse.stable and dense.stable


def test_sparse_path_finds_rigid_body_modes_of_a_free_beam(monkeypatch):
    model = am.straight_beam("beam3d", n_elements=20, root="free", **STEEL)
    dense, sparse = both(model, 8, monkeypatch=monkeypatch)
    # 5 rigid-body modes (no torsion DOF): zero up to round-off (measured up to
    # 2e-12 of the first elastic eigenvalue); then the elastic ones
    lam = sparse.omega_squared
    assert np.all(np.abs(lam[:5]) < 1e-9 * lam[5]) and sparse.stable
    np.testing.assert_allclose(sparse.omega_squared[5:], dense.omega_squared[5:], rtol=AGREE)


@pytest.mark.parametrize("n_modes", [1, 3])
def test_sparse_path_finds_the_lowest_modes_of_an_unstable_column(n_modes, monkeypatch):
    model = am.straight_beam("beam2d", n_elements=30, root="clamped", **STEEL)
    # 10 x the Euler buckling load of a cantilever, pi^2 EI / (4 L^2): two
    # unstable modes, omega^2 = -8.2e5 and -1.8e4 1/s^2; the one nearest zero is
    # not the lowest, so a shift near zero would miss the lowest mode
    load = 10.0 * np.pi**2 * model.EI / (4 * STEEL["length"] ** 2)
    state = am.solve_static(model, forces={-1: (-load, 0.0)}, n_increments=4)
    assert state.success
    dense, sparse = both(model, n_modes, state, monkeypatch=monkeypatch)
    assert not sparse.stable and np.isnan(sparse.omega[0]) and sparse.omega_squared[0] < -1e5
    np.testing.assert_allclose(sparse.omega_squared, dense.omega_squared, rtol=AGREE)


def test_a_large_cantilever_takes_the_sparse_path_and_has_euler_bernoulli_modes():
    model = am.straight_beam("beam2d", n_elements=300, root="clamped", **STEEL)
    assert model.n_red > eigen.MAX_DENSE
    omega = am.natural_frequencies(model, 3)
    beta_l = np.array([1.87510407, 4.69409113, 7.85475744])  # REFERENCE.md section 3
    L = STEEL["length"]
    exact = beta_l**2 * np.sqrt(model.EI / (STEEL["density"] * STEEL["area"] * L**4))
    # the physics bound of test_eigen.py (1e-4) ...
    np.testing.assert_allclose(omega, exact, rtol=1e-4)
    # ... and a regression bound, 3x the measured 9.8e-8 (the dense eigh of the
    # same matrices is off by 5e-5 in mode 1: round-off of omega_max^2 ~ 1e12 omega_1^2)
    np.testing.assert_allclose(omega, exact, rtol=3e-7)
