"""The mesh and assembly layer: connectivity checks, scatter, pattern, linear solvers.

Reference: issue 6 ("meshes with connectivity, assembly from connectivity
alone, linear solvers chosen by structure") and shared/STYLE.md (bad
arguments raise ValueError naming the argument and the value).
"""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse as sp

import ancf_model as am
from ancf_model import assembly
from ancf_model.solvers import linear

MATERIAL = dict(youngs_modulus=2.0e3, density=3.0, area=0.5, second_moment=0.07)


def nodes(n_nodes):
    pos = np.zeros((n_nodes, 2))
    pos[:, 0] = np.arange(n_nodes)
    return pos, np.tile((1.0, 0.0), (n_nodes, 1))


def build(conn, n_nodes=4):
    pos, slo = nodes(n_nodes)
    return am.beam_from_nodes("beam2d", pos, slo, connectivity=conn, **MATERIAL)


@pytest.mark.parametrize("conn, words", [
    (np.zeros((3, 3), dtype=int), "shape"),               # three nodes per element
    (np.zeros((0, 2), dtype=int), "shape"),               # no elements
    ([[0, 1], [1, 2], [2, 4]], "outside [0, 3]"),         # node 4 of 4 nodes
    ([[0, 1], [1, 2], [2, -1]], "outside [0, 3]"),        # negative: refused, not wrapped
    ([[0, 1], [1, 1], [2, 3]], "repeats a node"),
    ([[0, 1], [1, 2], [1, 3]], "node 1 starts 2"),        # a branch
    ([[0, 1], [2, 1], [1, 3]], "node 1 ends 2"),          # a reversed element
    ([[0, 1], [1, 2]], "one chain through all 4 nodes"),  # node 3 unused
    ([[0, 1], [2, 3], [3, 2]], "one chain through all 4 nodes"),  # a chain and a ring
    ([[1, 2], [2, 3], [3, 1]], "one chain through all 4 nodes"),  # a ring, node 0 unused
    ([[0.0, 1.0], [1.0, 2.5], [2.0, 3.0]], "integer"),
    (np.ones((3, 2), dtype=bool), "integer"),
])
def test_bad_connectivity_is_refused_with_a_reason(conn, words):
    with pytest.raises(ValueError, match="connectivity") as info:
        build(conn)
    assert words in str(info.value), str(info.value)


def test_whole_float_connectivity_and_any_element_order_are_accepted():
    model = build(np.array([[2.0, 3.0], [0.0, 1.0], [1.0, 2.0]]))
    assert (model.root_node, model.tip_node) == (0, 3) and not model.chain
    np.testing.assert_array_equal(model.mesh.connectivity[0], [2, 3])


def test_zero_length_elements_are_refused_for_any_numbering():
    pos, slo = nodes(3)
    pos[2] = pos[0]
    with pytest.raises(ValueError, match="repeat a node"):
        am.beam_from_nodes("beam2d", pos, slo, connectivity=[[1, 0], [0, 2]], **MATERIAL)


def test_slopes_against_the_element_direction_are_refused():
    pos, slo = nodes(3)
    with pytest.raises(ValueError, match="slope of element 1 .* points against"):
        # element 1 runs from node 2 (x = 2) to node 1 (x = 1), its slopes point +x
        am.beam_from_nodes("beam2d", pos, slo, connectivity=[[0, 2], [2, 1]], **MATERIAL)


def shuffled_model(element="beam2d", n=5, **kw):
    dim = 2 if element == "beam2d" else 3
    perm = np.random.default_rng(7).permutation(n + 1)
    pos, slo = np.zeros((n + 1, dim)), np.zeros((n + 1, dim))
    pos[perm, 0], slo[:, 0] = np.linspace(0.0, 1.0, n + 1), 1.0
    return am.beam_from_nodes(element, pos, slo, connectivity=np.stack((perm[:-1], perm[1:]), 1),
                              **MATERIAL, **kw)


@pytest.mark.parametrize("dtype", [float, complex])
def test_the_general_scatter_equals_the_chain_slicing_bit_for_bit(dtype):
    model = am.straight_beam("beam3d", length=1.0, n_elements=5, **MATERIAL)
    rng = np.random.default_rng(1)
    fe = rng.standard_normal((5, 4, 3)).astype(dtype)
    if dtype is complex:
        fe += 1j * rng.standard_normal(fe.shape)
    general = dataclasses.replace(model, chain=False)
    np.testing.assert_array_equal(assembly.scatter(general, fe), assembly.scatter(model, fe))


def test_fill_order_gives_a_shuffled_beam_the_band_of_the_chain():
    chain = am.straight_beam("beam2d", length=1.0, n_elements=5, **MATERIAL)
    other = shuffled_model()
    assert other.pattern.u == chain.pattern.u == 7  # 2 nodes x 4 DOFs - 1
    assert other.pattern.n_red == chain.pattern.n_red


@pytest.mark.parametrize("root", ["free", "pinned", "clamped"])
def test_both_storages_hold_the_reduced_matrix_and_factor_to_its_solution(root):
    model = shuffled_model("beam3d", root=root)
    k = assembly.element_kernels(model, model.q0, 2)[2] + 10.0 * model.mass_elements
    dense = assembly.reduced_csr(model, k).toarray()
    b = np.random.default_rng(2).standard_normal(model.n_red)
    x = np.linalg.solve(dense, b)
    for path in ("banded", "sparse"):
        m = dataclasses.replace(model, linear_solver=path)
        factor = linear.factorize(m, assembly.reduced(m, k))
        # a well-conditioned SPD system: the factorizations agree to round-off
        np.testing.assert_allclose(factor.solve(b), x, rtol=0, atol=1e-10 * np.max(np.abs(x)))
    p = model.pattern
    csr = sp.csr_matrix((assembly.sparse_values(model, k), p.indices, p.indptr))
    # the same sums in another order: round-off of the largest entry
    np.testing.assert_allclose(csr.toarray(), dense, rtol=0, atol=1e-14 * np.max(np.abs(dense)))


def test_the_solver_is_chosen_by_the_width_of_the_band():
    assert linear.choose(SimpleNamespace(u=linear.MAX_BANDED_SUPERDIAGONALS)) == "banded"
    assert linear.choose(SimpleNamespace(u=linear.MAX_BANDED_SUPERDIAGONALS + 1)) == "sparse"
    assert am.straight_beam("beam3d", length=1.0, n_elements=64,
                            **MATERIAL).linear_solver == "banded"


def test_a_singular_sparse_matrix_is_a_linalg_error():
    model = dataclasses.replace(shuffled_model(root="free"), linear_solver="sparse")
    zero = np.zeros_like(model.mass_elements)
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        linear.factorize(model, assembly.reduced(model, zero))
    with pytest.raises(np.linalg.LinAlgError, match="non-finite"):
        linear.factorize(model, assembly.reduced(model, np.full_like(zero, np.nan)))
