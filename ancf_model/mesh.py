"""Meshes as arrays: nodes, nodal vectors, connectivity and named node sets.

A :class:`Mesh` is what the assembly needs of a discretisation: reference
node positions, reference nodal vectors (the beam's slope ``r'``; a plate
will carry ``r_x, r_y(, r_xy)``), the connectivity (element -> node
indices) and named node sets.  Nothing in the assembly assumes that
consecutive elements share a node or that nodes are ordered.

A :class:`BeamMesh` adds the element reference lengths: the arc lengths of
the reference Hermite curves, so the material coordinate is the reference
arc length.  Its element ``e`` runs from node ``connectivity[e, 0]`` to
``connectivity[e, 1]``; the node sets ``"root"`` and ``"tip"`` hold the
beam's first and last node.
"""
from dataclasses import dataclass, field

import numpy as np

from .elements.base import hermite
from .quadrature import gauss_unit


def chain(n_elements: int) -> np.ndarray:
    """The chain connectivity ``[[0, 1], [1, 2], ...]``, shape (n_elements, 2)."""
    return np.stack((np.arange(n_elements), np.arange(1, n_elements + 1)), axis=1)


@dataclass(frozen=True, eq=False)
class Mesh:
    """Reference discretisation: nodes, nodal vectors, connectivity, node sets.

    Attributes
    ----------
    positions : ndarray, shape (n_nodes, dim)
        Reference node positions [m].
    vectors : ndarray, shape (n_nodes, n_vectors, dim)
        Reference nodal vectors (beam: the slope ``dr/dx`` [1]).
    connectivity : ndarray of int, shape (n_elements, nodes_per_element)
        Node indices of each element, in the element's local node order.
    node_sets : dict of str -> ndarray of int
        Named sets of node indices (beams: ``"root"``, ``"tip"``).
    """

    positions: np.ndarray
    vectors: np.ndarray
    connectivity: np.ndarray
    node_sets: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.positions.shape[0]

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return self.connectivity.shape[0]

    @property
    def dim(self) -> int:
        """Space dimension (2 or 3)."""
        return self.positions.shape[1]

    @property
    def is_chain(self) -> bool:
        """Whether the connectivity is the chain ``0-1-2-...`` in order."""
        c = self.connectivity
        return c.shape[1] == 2 and c.shape[0] + 1 == self.n_nodes \
            and np.array_equal(c, chain(c.shape[0]))

    def coordinates(self) -> np.ndarray:
        """Reference coordinate vector ``q0``, node-major ``[r, vectors...]``."""
        return np.concatenate((self.positions[:, None], self.vectors), axis=1).ravel()


@dataclass(frozen=True, eq=False)
class BeamMesh(Mesh):
    """Reference geometry of a beam (one slope vector per node).

    Attributes
    ----------
    lengths : ndarray, shape (n_elements,)
        Element reference arc lengths [m].
    """

    lengths: np.ndarray = None

    @property
    def slopes(self) -> np.ndarray:
        """Reference slope vectors ``dr/dx`` (n_nodes, dim) [1]."""
        return self.vectors[:, 0]


def _arc_lengths(positions, slopes, connectivity, n_iter: int = 50) -> np.ndarray:
    """Arc lengths ``l`` of the elements' Hermite curves, solving ``l = arc(l)``."""
    xi, w = gauss_unit(8)
    a, b = connectivity[:, 0], connectivity[:, 1]
    chords = np.sqrt(np.sum((positions[b] - positions[a]) ** 2, axis=1))
    e = np.stack((positions[a], slopes[a], positions[b], slopes[b]), axis=1)
    lengths = chords.copy()
    for _ in range(n_iter):
        d1 = hermite(xi, lengths, 1)  # d/dx; times l gives d/dxi
        dr = np.einsum("egi,eid->egd", d1, e) * lengths[:, None, None]
        new = np.sqrt(np.sum(dr * dr, axis=-1)) @ w
        if np.allclose(new, lengths, rtol=1e-15, atol=0.0):
            return new
        lengths = new
    return lengths


def beam_mesh(positions, slopes, connectivity, lengths, root: int, tip: int) -> BeamMesh:
    """A :class:`BeamMesh` from arrays (no checks; see :func:`mesh_from_nodes`)."""
    sets = {"root": np.array([root]), "tip": np.array([tip])}
    return BeamMesh(np.asarray(positions, dtype=float), np.asarray(slopes, dtype=float)[:, None],
                    np.asarray(connectivity, dtype=int), sets, np.asarray(lengths, dtype=float))


def straight_mesh(length: float, n_elements: int, origin, direction) -> BeamMesh:
    """Uniform straight beam from ``origin`` along the unit ``direction``."""
    origin = np.asarray(origin, dtype=float)
    direction = np.asarray(direction, dtype=float)
    direction = direction / np.sqrt(direction @ direction)
    s = np.linspace(0.0, length, n_elements + 1)
    positions = origin + s[:, None] * direction
    slopes = np.tile(direction, (n_elements + 1, 1))
    lengths = np.full(n_elements, length / n_elements)
    return beam_mesh(positions, slopes, chain(n_elements), lengths, 0, n_elements)


def mesh_from_nodes(positions, slopes, connectivity=None) -> BeamMesh:
    """Mesh through given nodes and slopes; lengths are Hermite arc lengths.

    ``connectivity`` (n_elements, 2) of node indices defaults to the chain
    ``0-1-2-...``; any other must describe one beam (see :func:`beam_ends`).
    Each element runs from its first node to its second, so both its nodes'
    slopes must point along the chord (positive dot product); otherwise the
    Hermite curve would double back (a ValueError).
    """
    positions = np.array(positions, dtype=float)
    slopes = np.array(slopes, dtype=float)
    n = positions.shape[0]
    conn = chain(n - 1) if connectivity is None else check_connectivity(connectivity, n, 2)
    root, tip = beam_ends(conn, n)
    chords = positions[conn[:, 1]] - positions[conn[:, 0]]
    if np.any(np.sum(chords**2, axis=1) == 0.0):
        raise ValueError("positions must not repeat a node (zero-length element)")
    against = np.flatnonzero(np.any(np.einsum("ed,end->en", chords, slopes[conn]) <= 0.0, axis=1))
    if against.size:
        e = int(against[0])
        raise ValueError(f"slopes: a slope of element {e} (connectivity {conn[e].tolist()}) points "
                         "against the element, which runs from its first node to its second; "
                         "reverse the element or the slopes")
    return beam_mesh(positions, slopes, conn, _arc_lengths(positions, slopes, conn), root, tip)


def check_connectivity(connectivity, n_nodes: int, nodes_per_element: int) -> np.ndarray:
    """``connectivity`` as an int array (n_elements, nodes_per_element); ValueError if bad.

    Refused: a wrong shape, no elements, non-integer entries, node indices
    outside ``[0, n_nodes)`` (negative indices are refused: they would make
    the topology depend on the node count) and an element that repeats a
    node.
    """
    c = np.asarray(connectivity)
    if c.ndim != 2 or c.shape[1] != nodes_per_element or c.shape[0] < 1:
        raise ValueError(f"connectivity must be an array of shape (n_elements >= 1, "
                         f"{nodes_per_element}), got shape {c.shape}")
    if c.dtype == bool or not (np.issubdtype(c.dtype, np.integer)
                               or (np.issubdtype(c.dtype, np.floating)
                                   and np.all(np.isfinite(c)) and np.all(c == np.round(c)))):
        raise ValueError(f"connectivity must hold integer node indices, got dtype {c.dtype}")
    c = c.astype(int)
    bad = np.flatnonzero(np.any((c < 0) | (c >= n_nodes), axis=1))
    if bad.size:
        raise ValueError(f"connectivity: element {bad[0]} has nodes {c[bad[0]].tolist()}, "
                         f"outside [0, {n_nodes - 1}]")
    srt = np.sort(c, axis=1)
    rep = np.flatnonzero(np.any(srt[:, 1:] == srt[:, :-1], axis=1))
    if rep.size:
        raise ValueError(f"connectivity: element {rep[0]} repeats a node: {c[rep[0]].tolist()}")
    return c


def beam_ends(connectivity: np.ndarray, n_nodes: int) -> tuple[int, int]:
    """Root and tip of a checked beam connectivity; ValueError unless it is one beam.

    A beam's elements, listed in any order and with any node numbering, must
    form one unbranched chain from the root to the tip that uses every node:
    every node starts at most one element and ends at most one (so the
    elements are oriented alike: the slope ``dr/dx`` of a shared node means
    the same in both), and following the elements from the root (the node
    that ends none) reaches every node.  Disconnected meshes, rings,
    branches, reversed elements and unused nodes are refused.
    """
    c = connectivity
    starts = np.bincount(c[:, 0], minlength=n_nodes)
    ends = np.bincount(c[:, 1], minlength=n_nodes)
    for what, count in (("starts", starts), ("ends", ends)):
        if np.any(count > 1):
            node = int(np.flatnonzero(count > 1)[0])
            raise ValueError(f"connectivity: node {node} {what} {count[node]} elements; a beam's "
                             "elements form one chain, each oriented from root to tip")
    roots = np.flatnonzero((starts == 1) & (ends == 0))
    after = np.full(n_nodes, -1)
    after[c[:, 0]] = c[:, 1]
    node, steps = (int(roots[0]), 0) if roots.size == 1 else (-1, -1)
    while steps >= 0 and after[node] >= 0:
        node, steps = int(after[node]), steps + 1
    if steps != n_nodes - 1 or c.shape[0] != n_nodes - 1:
        raise ValueError(f"connectivity must form one chain through all {n_nodes} nodes "
                         f"({n_nodes - 1} elements from the root to the tip), got "
                         f"{c.shape[0]} elements and {roots.size} chain starts (unused nodes, "
                         "a ring or a disconnected mesh)")
    return int(roots[0]), node


def one_node(key, mesh, what: str) -> int:
    """The node index (>= 0) that ``key`` names: an index or a set of one node.

    Negative indices count from the end of the node list.  ValueError,
    naming ``what``, if ``key`` names no node or a set of several.
    """
    n = mesh.n_nodes
    if isinstance(key, str):
        nodes = mesh.node_sets.get(key)
        if nodes is None or len(nodes) != 1:
            raise ValueError(f"{what} must be a node index in [{-n}, {n - 1}] or the name "
                             f"of a node set of one node {sorted(mesh.node_sets)}, got {key!r}")
        return int(nodes[0])
    if isinstance(key, (bool, np.bool_)) or not isinstance(key, (int, np.integer)) \
            or not -n <= key < n:
        raise ValueError(f"{what} must be a node index in [{-n}, {n - 1}] or a node set "
                         f"name {sorted(mesh.node_sets)}, got {key!r}")
    return int(key) % n
