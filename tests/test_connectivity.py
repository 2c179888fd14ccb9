"""Connectivity: any node numbering gives the physics of the chain (issue 6).

A beam built through ``beam_from_nodes(..., connectivity=...)`` with its nodes
numbered at random and its elements listed in random order is the same beam
as the chain ``0-1-2-...``: static and dynamic results agree to 1e-9
relative through both linear-solver paths (banded Cholesky after the
fill-reducing renumbering, and SuperLU).  The chain itself gives today's
numbers: ``tests/data/chain_regression.json`` holds the pendulum tip and the
elastica tips computed before connectivity existed.
"""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import ancf_model as am

DATA = Path(__file__).parent / "data" / "chain_regression.json"
MATERIAL = dict(youngs_modulus=0.7e6, density=5540.0, area=0.0018, second_moment=1.215e-8)
PENDULUM = dict(length=1.2, **MATERIAL)  # Berzeri & Shabana's flexible pendulum
# Mattiasson's elastica as in test_static_benchmarks: EI = 1, L = 1, P = lam EI / L^2
ELASTICA = dict(length=1.0, youngs_modulus=1e6, density=1.0, area=1.0, second_moment=1e-6)
#: agreement of a renumbered beam with the chain: the issue's bound.  The same
#: sums are formed in another order (measured: up to 5e-14 relative over 0.2 s)
SAME_PHYSICS = 1e-9
PATHS = ("banded", "sparse")


def chain_nodes(element, n, length=1.2, curved=False):
    """Nodes and slopes of a straight (or quarter-circle) beam, numbered as a chain."""
    dim = 2 if element == "beam2d" else 3
    pos, slo = np.zeros((n + 1, dim)), np.zeros((n + 1, dim))
    if curved:
        th = np.linspace(0.0, 0.5 * np.pi, n + 1)
        r = length / (0.5 * np.pi)
        pos[:, 0], pos[:, 1] = r * np.sin(th), r * (1.0 - np.cos(th))
        slo[:, 0], slo[:, 1] = np.cos(th), np.sin(th)
    else:
        pos[:, 0], slo[:, 0] = np.linspace(0.0, length, n + 1), 1.0
    return pos, slo


def shuffled(pos, slo, seed=0):
    """The same nodes numbered at random, elements in random order.

    Returns the renumbered positions and slopes, the connectivity and
    ``perm``: chain node ``k`` is node ``perm[k]`` of the shuffled beam.
    """
    rng = np.random.default_rng(seed)
    n = pos.shape[0] - 1
    perm = rng.permutation(n + 1)
    p, s = np.empty_like(pos), np.empty_like(slo)
    p[perm], s[perm] = pos, slo
    conn = np.stack((perm[:-1], perm[1:]), axis=1)[rng.permutation(n)]
    return p, s, conn, perm


def pair(element, n, path, curved=False, **kw):
    """(chain model, shuffled model on the given linear-solver path, perm)."""
    pos, slo = chain_nodes(element, n, curved=curved)
    mat = MATERIAL | kw
    chain = am.beam_from_nodes(element, pos, slo, **mat)
    p, s, conn, perm = shuffled(pos, slo)
    other = am.beam_from_nodes(element, p, s, connectivity=conn, **mat)
    assert other.linear_solver == "banded" and not other.chain
    if path == "sparse":  # the path a mesh with a wide band takes
        other = dataclasses.replace(other, linear_solver="sparse")
    return chain, other, perm


def in_chain_order(model, perm, q):
    """Coordinates (..., n_dof) of the shuffled model in the chain's node order."""
    per_node = 2 * model.dim
    return q.reshape(q.shape[:-1] + (model.n_nodes, per_node))[..., perm, :].reshape(q.shape)


def relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


def test_the_default_connectivity_is_the_chain_with_root_and_tip_at_its_ends():
    pos, slo = chain_nodes("beam2d", 4)
    model = am.beam_from_nodes("beam2d", pos, slo, **MATERIAL)
    np.testing.assert_array_equal(model.mesh.connectivity, [[0, 1], [1, 2], [2, 3], [3, 4]])
    assert model.chain and (model.root_node, model.tip_node) == (0, 4)
    assert model.mesh.vectors.shape == (5, 1, 2)
    np.testing.assert_array_equal(model.mesh.positions, pos)  # the reference positions


def test_root_and_tip_of_a_shuffled_beam_are_its_end_nodes():
    chain, other, perm = pair("beam2d", 6, "banded", root="pinned")
    assert (other.root_node, other.tip_node) == (perm[0], perm[-1])
    np.testing.assert_array_equal(other.mesh.node_sets["root"], [perm[0]])
    # the support `root` sits at the root node, not at node 0
    assert dict(other.supports)[int(perm[0])] == "pinned"
    # the element lengths are the chain's, element by element (the same arithmetic)
    chain_element = np.argsort(perm)[other.mesh.connectivity[:, 0]]
    np.testing.assert_array_equal(other.mesh.lengths, chain.mesh.lengths[chain_element])


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("element,curved", [("beam2d", False), ("beam2d", True),
                                            ("beam3d", False)])
def test_a_shuffled_beam_has_the_static_equilibrium_of_the_chain(element, curved, path):
    chain, other, perm = pair(element, 8, path, curved=curved, root="clamped")
    d = chain.dim
    force, g, p = np.r_[0.2, -0.5, 0.3][:d], np.r_[0.0, -9.81, 1.0][:d], np.r_[0.0, 0.3, 0.1][:d]
    torque = 0.05 if d == 2 else np.array([0.0, 0.0, 0.05])
    a = am.solve_static(chain, forces={chain.tip_node: force}, torques={4: torque}, gravity=g,
                        distributed=p, n_increments=2)
    b = am.solve_static(other, forces={other.tip_node: force}, torques={int(perm[4]): torque},
                        gravity=g, distributed=p, n_increments=2)
    assert a.success and b.success
    assert relative(a.q, in_chain_order(other, perm, b.q)) < SAME_PHYSICS
    assert relative(a.tip, b.tip) < SAME_PHYSICS
    assert a.stable == b.stable


@pytest.mark.parametrize("path", PATHS)
def test_a_shuffled_pinned_beam_hangs_like_the_chain_from_a_singular_start(path):
    chain, other, perm = pair("beam2d", 8, path, root="pinned")
    a = am.solve_static(chain, gravity=(0.0, -9.81))
    b = am.solve_static(other, gravity=(0.0, -9.81))
    assert a.success and b.success and a.tip[1] < -1.0  # it hangs (L = 1.2 m)
    assert relative(a.q, in_chain_order(other, perm, b.q)) < SAME_PHYSICS


@pytest.mark.parametrize("path", PATHS)
def test_a_shuffled_pendulum_swings_like_the_chain(path):
    chain, other, perm = pair("beam2d", 12, path, root="pinned")
    run = dict(t_end=0.2, dt=1e-4, gravity=(0.0, -9.81), save_every=100)
    a, b = am.simulate(chain, **run), am.simulate(other, **run)
    assert a.success and b.success
    assert relative(a.q, in_chain_order(other, perm, b.q)) < SAME_PHYSICS
    assert relative(a.tip, b.tip) < SAME_PHYSICS
    # energies are sums over elements: the same to round-off of the total
    assert np.max(np.abs(a.energy - b.energy)) < SAME_PHYSICS * np.max(a.energies["kinetic"])


@pytest.mark.parametrize("path", PATHS)
# a curved beam3d reference warns (no out-of-plane stiffness); the comparison holds regardless
@pytest.mark.filterwarnings("ignore::ancf_model.CurvedReferenceWarning")
def test_a_shuffled_damped_3d_beam_under_loads_moves_like_the_chain(path):
    chain, other, perm = pair("beam3d", 6, path, curved=True, root="clamped", damping=1e-3)
    tq = np.array([0.0, 0.0, 2e-3])

    def run(model, node_of):
        integ = am.GeneralizedAlpha(model, h_max=1e-4, gravity=(0.0, -9.81, 0.5),
                                    forces=lambda t: {node_of(6): (0.0, 0.0, np.sin(40 * t))},
                                    torques={node_of(3): tq})
        assert integ.step_to(0.05)
        return integ

    a = run(chain, lambda k: k)
    b = run(other, lambda k: int(perm[k]))
    assert relative(a.state.q, in_chain_order(other, perm, b.state.q)) < SAME_PHYSICS
    assert relative(a.state.v, in_chain_order(other, perm, b.state.v)) < SAME_PHYSICS
    ra, rb = a.reaction(), b.reaction()
    assert relative(ra[0], rb[perm[0]]) < SAME_PHYSICS  # the support force at the root


def test_a_shuffled_beam_has_the_natural_frequencies_of_the_chain():
    chain, other, _ = pair("beam2d", 8, "banded", root="clamped")
    np.testing.assert_allclose(am.natural_frequencies(other, 4),
                               am.natural_frequencies(chain, 4), rtol=SAME_PHYSICS)


def test_negative_node_indices_count_from_the_end_of_the_node_list():
    chain, other, perm = pair("beam2d", 4, "banded", root="clamped")
    last = other.n_nodes - 1
    a = am.solve_static(other, forces={-1: (0.0, -0.01)})
    b = am.solve_static(other, forces={last: (0.0, -0.01)})
    np.testing.assert_array_equal(a.q, b.q)
    # on the chain, the last node is the tip
    assert chain.tip_node == chain.n_nodes - 1


def compute_chain_results():
    """Pendulum tips (t = 0.1 ... 1 s) and elastica tips (lam = 1 ... 10) of chains."""
    out = {}
    for n in (8, 16):
        model = am.straight_beam("beam2d", n_elements=n, root="pinned", **PENDULUM)
        sim = am.simulate(model, t_end=1.0, dt=1e-4, gravity=(0.0, -9.81), save_every=1000)
        out[f"pendulum_{n}"] = sim.tip[1:].tolist()
    for strain in ("elastic-line", "green"):
        model = am.straight_beam("beam2d", n_elements=16, root="clamped", strain=strain,
                                 **ELASTICA)
        tips = [am.solve_static(model, forces={-1: (0.0, -float(lam))}, n_increments=4).tip
                for lam in range(1, 11)]
        out[f"elastica_{strain}"] = np.array(tips).tolist()
    return out


def test_the_chain_gives_the_results_from_before_connectivity():
    saved = json.loads(DATA.read_text())["results"]
    now = compute_chain_results()
    for key, value in saved.items():
        # the bound; a round-off change of the inputs (1e-15) moves the
        # pendulum tip by about 1e-14 of L within 1 s (measured)
        assert relative(np.array(value), np.array(now[key])) < 1e-12, key
