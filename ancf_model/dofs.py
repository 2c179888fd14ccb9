"""DOF numbering and supports as a linear map ``q = q_fixed + T z``.

Supports (per node)
-------------------
``"free"``
    No constraint.
``"pinned"``
    Position fixed; the slope (rotation and stretch) is free.
``"clamped"``
    Position fixed and the slope *direction* fixed: ``r' = s t0`` with the
    reference unit tangent ``t0``.  The slope length ``s`` -- the axial
    stretch at the node -- stays a free DOF.  For gradient-deficient ANCF
    elements fixing all of ``r'`` would also forbid axial strain at the
    support (``eps = |r'| - 1 = 0`` there), an artificial constraint that
    stiffens the beam under axial load; fixing only the direction is the
    clamp of the continuum beam (no rotation, free Poisson-free stretch).

``(position, slope)``
    Single components held: tuples of the component indices (global axes)
    of ``r`` and of ``r'`` fixed at their values in ``q_fixed``, e.g.
    ``((1,), ())`` holds only ``r_y`` (a roller on a surface normal to y).
    The public forms :class:`ancf_model.Fixed` and
    :class:`ancf_model.Prescribed` map to these (see
    :func:`ancf_model.constraints.kinds`).

``T`` has orthonormal columns and each row at most one entry, so the
reduced coordinates are ``z = T.T (q - q_fixed)``.
"""
import numpy as np
import scipy.sparse as sp

SUPPORTS = ("free", "pinned", "clamped")


def position_dofs(node: int, dim: int) -> np.ndarray:
    """Global indices of the position DOFs of ``node``."""
    return 2 * dim * node + np.arange(dim)


def slope_dofs(node: int, dim: int) -> np.ndarray:
    """Global indices of the slope DOFs of ``node``."""
    return 2 * dim * node + dim + np.arange(dim)


def fixed_components(kind, dim: int) -> tuple:
    """The held components ``(position, slope)`` of a node's support.

    ``kind`` is ``"free"``, ``"pinned"``, ``"clamped"`` or a pair of tuples
    of component indices ``(position, slope)`` held at their reference
    values (see :mod:`ancf_model.constraints` for the public forms).  Each
    returned part is a tuple of component indices, or ``"direction"`` for
    the slope of a clamp (its direction held, its length free).
    """
    every = tuple(range(dim))
    if kind == "free":
        return (), ()
    if kind == "pinned":
        return every, ()
    if kind == "clamped":
        return every, "direction"
    return tuple(tuple(part) for part in kind)


def reduction(q0: np.ndarray, dim: int, supports: dict, order=None,
              n_vectors: int = 2) -> tuple:
    """Build the support map.

    Parameters
    ----------
    q0 : ndarray, shape (n_dof,)
        Reference coordinates.
    dim : int
        Space dimension.
    supports : dict
        ``node -> kind`` (non-negative node indices), a kind as in
        :func:`fixed_components`.
    order : ndarray of int, shape (n_nodes,), optional
        Order in which the nodes' free coordinates are numbered (default
        ``0, 1, 2, ...``); a fill-reducing order keeps the reduced matrices
        banded for any node numbering (see
        :func:`ancf_model.assembly.fill_order`).
    n_vectors : int
        Nodal vectors per node, the position included (beams 2: ``r, r'``;
        the 48-DOF plate 4).  A kind given as a tuple has one tuple of held
        components per nodal vector (missing ones are free).

    Returns
    -------
    target : ndarray of int, shape (n_dof,)
        Reduced index of each full DOF, -1 where the DOF is prescribed.
    coef : ndarray, shape (n_dof,)
        Entry of ``T`` in that row (0 where prescribed).
    q_fixed : ndarray, shape (n_dof,)
        Prescribed part of ``q``.
    """
    n_dof = q0.size
    n_nodes = n_dof // (n_vectors * dim)
    target = np.full(n_dof, -1)
    coef = np.zeros(n_dof)
    fixed = np.zeros(n_dof, dtype=bool)
    count = 0
    for node in range(n_nodes) if order is None else map(int, order):
        held = fixed_components(supports.get(node, "free"), dim)
        rows = n_vectors * dim * node + np.arange(n_vectors * dim).reshape(n_vectors, dim)
        held = tuple(held) + ((),) * (n_vectors - len(held))
        for idx, comps in zip(rows, held):
            if comps == "direction":
                t0 = q0[idx] / np.sqrt(q0[idx] @ q0[idx])
                target[idx], coef[idx] = count, t0
                count += 1
                continue
            free = idx[[c for c in range(dim) if c not in comps]]
            target[free] = count + np.arange(free.size)
            coef[free] = 1.0
            count += free.size
            fixed[idx[list(comps)]] = True
    q_fixed = np.where(fixed, q0, 0.0)
    return target, coef, q_fixed


def reduction_matrix(target: np.ndarray, coef: np.ndarray) -> sp.csr_matrix:
    """Sparse ``T`` (n_dof, n_red) from :func:`reduction`'s output."""
    rows = np.flatnonzero(target >= 0)
    n_red = int(target.max()) + 1
    return sp.csr_matrix((coef[rows], (rows, target[rows])),
                         shape=(target.size, n_red))
