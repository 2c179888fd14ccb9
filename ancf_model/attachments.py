"""Discrete parts attached to nodes: point masses, springs and dampers.

``attachments=[...]`` of :func:`ancf_model.straight_beam` and
:func:`ancf_model.beam_from_nodes` takes

* ``PointMass(node, mass)``: a particle of ``mass`` [kg] at the node's
  position (no rotary inertia).  It adds ``m I`` to the mass matrix and
  ``m g`` to the gravity force.
* ``Spring(node, stiffness, damping=0.0, anchor=None, rest_length=None)``:
  a spring with a parallel damper between the node's position and an
  anchor: ``anchor=None`` is ground at the node's reference position, a
  node (index or node-set name) makes it a spring between two nodes, a
  point (dim,) [m] is a ground point.  With ``rest_length=None`` it is a
  *linear* (vector) spring, ``F = -k (d - d0) - c d_dot`` on the node with
  ``d`` the separation node - anchor and ``d0`` its reference value: the
  same stiffness in every direction, linear in the coordinates.  With
  ``rest_length = L0`` (>= 0, [m]) it is an *axial* spring along the line
  of the two points, ``F = -(k (|d| - L0) + c e.d_dot) e`` with ``e =
  d / |d|``: geometrically exact, for large rotations (a rope's hook, a
  pendulum's bungee).  The opposite force acts on the other node.

Every attachment is represented as a small block over the nodal vectors
of its node(s), padded to the width of an element, so that assembly and
the sparsity pattern treat it like an element (see :mod:`ancf_model.system`).
"""
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from .validation import positive, shown


@dataclass(frozen=True)
class PointMass:
    """A particle at a node.

    Parameters
    ----------
    node : int or str
        Node index (negative ones count from the end) or node-set name
        (``"tip"``) of a set of one node.
    mass : float
        Mass [kg], > 0.
    """

    node: Union[int, str]
    mass: float

    def __post_init__(self):
        positive("PointMass mass", self.mass, "kg")


@dataclass(frozen=True)
class Spring:
    """A spring and parallel damper from a node to ground or to another node.

    Parameters
    ----------
    node : int or str
        Node index or node-set name (a set of one node).
    stiffness : float
        Spring rate k [N/m], >= 0.
    damping : float
        Damper rate c [N s/m], >= 0; default 0.
    anchor : None, int, str or sequence of float
        None (default): ground at the node's reference position; a node index or
        node-set name: the other node; a point (dim,) [m]: a ground point.
    rest_length : float, optional
        None (default): linear vector spring; else the rest length L0 [m] >= 0 of an
        axial spring (see the module docstring).
    """

    node: Union[int, str]
    stiffness: float
    damping: float = 0.0
    anchor: object = None
    rest_length: Optional[float] = None

    def __post_init__(self):
        positive("Spring stiffness", self.stiffness, "N/m", allow_zero=True)
        positive("Spring damping", self.damping, "N s/m", allow_zero=True)
        if self.rest_length is not None:
            positive("Spring rest_length", self.rest_length, "m", allow_zero=True)
        if self.stiffness == 0.0 and self.damping == 0.0:
            raise ValueError("Spring: stiffness and damping are both 0; give at least one")


@dataclass(frozen=True, eq=False)
class Parts:
    """Attachments resolved to arrays (node indices >= 0, SI units).

    ``mass_nodes``, ``masses``: point masses.  Springs: ``nodes`` (s,),
    ``others`` (s,) (-1 for ground), ``anchors`` (s, dim) ground points,
    ``k``, ``c``, ``rest`` (s,) (nan: linear vector spring), ``d0`` (s, dim)
    reference separations.  ``index`` (n_parts, 4) are the rows of
    ``q.reshape(-1, dim)`` of each part's block: point masses first, then
    springs.
    """

    mass_nodes: np.ndarray
    masses: np.ndarray
    nodes: np.ndarray
    others: np.ndarray
    anchors: np.ndarray
    k: np.ndarray
    c: np.ndarray
    rest: np.ndarray
    d0: np.ndarray
    index: np.ndarray

    @property
    def n_springs(self) -> int:
        return self.nodes.size

    def __len__(self) -> int:
        return self.index.shape[0]


def resolve(attachments, positions: np.ndarray, node_of) -> Parts:
    """:class:`Parts` from a sequence of attachments.

    ``positions`` (n_nodes, dim) are the reference node positions;
    ``node_of(key, what)`` turns a node index or set name into an index
    (ValueError naming ``what`` if it does not name one node).
    """
    items = () if attachments is None else tuple(attachments)
    for item in items:
        if not isinstance(item, (PointMass, Spring)):
            raise ValueError(f"attachments must be ancf_model.PointMass or ancf_model.Spring "
                             f"objects, got {shown(item)}")
    dim = positions.shape[1]
    masses = [a for a in items if isinstance(a, PointMass)]
    springs = [a for a in items if isinstance(a, Spring)]
    mass_nodes = np.array([node_of(a.node, "PointMass node") for a in masses], dtype=int)
    nodes = np.array([node_of(a.node, "Spring node") for a in springs], dtype=int)
    others, anchors = _anchors(springs, nodes, positions, node_of)
    ground = others < 0
    d0 = positions[nodes] - np.where(ground[:, None], anchors, positions[np.maximum(others, 0)]) \
        if springs else np.zeros((0, dim))
    rest = np.array([np.nan if a.rest_length is None else float(a.rest_length)
                     for a in springs])
    zero = np.flatnonzero(rest == 0.0)
    if zero.size and np.any(np.sum(d0[zero] ** 2, axis=1) == 0.0):
        raise ValueError("Spring: an axial spring (rest_length given) needs an anchor away "
                         "from its node in the reference configuration, or use "
                         "rest_length=None for a linear spring")
    index = np.concatenate((np.repeat(2 * mass_nodes[:, None], 4, axis=1),
                            np.stack((2 * nodes, 2 * np.where(ground, nodes, others)), axis=1)
                            [:, [0, 1, 0, 1]].reshape(-1, 4))).astype(int)
    return Parts(mass_nodes, np.array([float(a.mass) for a in masses]), nodes, others,
                 anchors, np.array([float(a.stiffness) for a in springs]),
                 np.array([float(a.damping) for a in springs]), rest, d0.reshape(-1, dim),
                 index.reshape(-1, 4))


def _anchors(springs, nodes, positions, node_of):
    """Other nodes (-1: ground) and ground points (s, dim) of the springs."""
    dim = positions.shape[1]
    others, anchors = [], []
    for spring, node in zip(springs, nodes):
        a = spring.anchor
        if a is None or not isinstance(a, (int, np.integer, str)):
            point = positions[node] if a is None else np.asarray(a, dtype=float)
            if point.shape != (dim,) or not np.all(np.isfinite(point)):
                raise ValueError(f"Spring anchor must be None, a node or a point of {dim} "
                                 f"finite coordinates [m], got {shown(a)}")
            others.append(-1)
            anchors.append(point)
            continue
        other = node_of(a, "Spring anchor")
        if other == node:
            raise ValueError(f"Spring anchor is the spring's own node {node}")
        others.append(other)
        anchors.append(np.zeros(dim))
    return np.array(others, dtype=int), np.array(anchors, dtype=float).reshape(-1, dim)


def offset(parts: Parts, n: int) -> Parts:
    """The same parts on a mesh whose nodes are renumbered by ``+ n``."""
    others = np.where(parts.others >= 0, parts.others + n, -1)
    return Parts(parts.mass_nodes + n, parts.masses, parts.nodes + n, others, parts.anchors,
                 parts.k, parts.c, parts.rest, parts.d0, parts.index + 2 * n)


def concatenate(a: Parts, b: Parts) -> Parts:
    """Parts of two meshes (``b`` already renumbered), point masses first."""
    cat = {f: np.concatenate((getattr(a, f), getattr(b, f)))
           for f in ("mass_nodes", "masses", "nodes", "others", "anchors", "k", "c", "rest",
                     "d0")}
    n_pm_a, n_pm_b = a.masses.size, b.masses.size
    index = np.concatenate((a.index[:n_pm_a], b.index[:n_pm_b], a.index[n_pm_a:],
                            b.index[n_pm_b:]))
    return Parts(index=index, **cat)
