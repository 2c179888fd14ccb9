"""Surface and edge loads of rectangular plate elements.

* ``pressure`` [Pa]: a follower pressure on the current normal,
  ``f = int p S^T (r_x x r_y) dx dy`` over the parameter rectangle
  (``r_x x r_y dx dy`` is the current area element times the normal ``n``,
  so positive ``p`` pushes along ``+n``); it depends on ``q``, and its
  derivative :func:`pressure_blocks` enters the tangent (not symmetric).
* ``edge_loads`` [N/m]: a dead load per unit reference edge length on an
  edge (``"left"``, ``"right"``, ``"bottom"``, ``"top"``), mapped to nodal
  vectors by :func:`edge_map` (``int S^T |r_s0| ds`` along the edge).
* ``edge_moments`` [N m/m = N]: a moment per unit reference edge length
  about the edge's reference tangent (:func:`edge_moment`), acting on the
  slope across the edge like a beam's nodal torque on its slope (for the
  roll-up of a strip); it depends on ``q``.
"""
import numpy as np

from . import assembly
from .elements.plate import skew
from .quadrature import gauss_unit

#: Gauss points along an edge
N_EDGE = 5
#: edge -> (parameter fixed, its value, corner indices of the element on that edge)
EDGES = {"left": (0, 0.0, (0, 3)), "right": (0, 1.0, (1, 2)),
         "bottom": (1, 0.0, (0, 1)), "top": (1, 1.0, (3, 2))}


def check_rectangles(model) -> None:
    """ValueError unless ``model`` has rectangular plate elements."""
    if model.element.parametric_dim != 2 or model.element.nodes_per_element != 4:
        raise ValueError(f"pressure and edge loads need a rectangular plate element "
                         f"(plate48, plate36), got {model.element.name}")


def edge_points(model, edge: str) -> list:
    """Per element on ``edge``: its nodal-vector rows (m,), the shape functions and the
    across-edge shape derivatives at the edge's Gauss points (each (n, m)), the
    reference unit tangents (n, 3) and the arc-length weights (n,) [m]."""
    check_rectangles(model)
    if edge not in EDGES:
        raise ValueError(f"edge must be one of {tuple(EDGES)}, got {edge!r}")
    fixed, value, corners = EDGES[edge]
    on_edge = set(int(n) for n in model.mesh.node_sets[edge])
    conn, q0 = model.mesh.connectivity, model.q0.reshape(-1, 3)
    s, w = gauss_unit(N_EDGE)
    pts = np.stack((np.full_like(s, value), s), 1) if fixed == 0 \
        else np.stack((s, np.full_like(s, value)), 1)
    d_along = (0, 1) if fixed == 0 else (1, 0)
    nv, out = model.element.vectors_per_node + 1, []
    for e in range(conn.shape[0]):
        if not all(int(conn[e, c]) in on_edge for c in corners):
            continue
        a, b = model.mesh.sizes[e]
        shape = model.element.shapes(pts[:, 0], pts[:, 1], a, b, 0, 0)
        along = model.element.shapes(pts[:, 0], pts[:, 1], a, b, *d_along)
        across = model.element.shapes(pts[:, 0], pts[:, 1], a, b, *d_along[::-1])
        rows = (nv * conn[e][:, None] + np.arange(nv)).ravel()
        tangent = along @ q0[rows]
        length = np.sqrt(np.sum(tangent * tangent, 1))
        out.append((rows, shape, across, tangent / length[:, None],
                    length * w * (b if fixed == 0 else a)))
    return out


def edge_map(model, edge: str) -> np.ndarray:
    """``(n_dof, 3)``: a dead load per unit reference length [N/m] on ``edge`` -> forces."""
    out = np.zeros((model.n_dof, 3))
    for rows, shape, _, _, ds in edge_points(model, edge):
        ints = shape.T @ ds                                                  # (m,)
        for axis in range(3):
            np.add.at(out[:, axis], 3 * rows + axis, ints)
    return out


def edge_moment(model, q: np.ndarray, edges: dict, stiffness: bool = False):
    """Force (n_dof,) [N] of edge moments per unit length [N] (and its derivative).

    ``edges`` maps an edge to ``(points, m)`` with ``points`` from
    :func:`edge_points`: the moment ``m`` about the edge's reference tangent
    ``t0`` turns the slope across the edge ``a = r_n``; its virtual work
    ``m t0 . (a x da) / |a|^2`` per length gives the force ``S_n^T m (t0 x a) / |a|^2``.
    With ``stiffness`` also ``d force / d q`` (n_dof, n_dof) as a dense array.
    """
    f = np.zeros(model.n_dof)
    k = np.zeros((model.n_dof, model.n_dof)) if stiffness else None
    rows3 = np.arange(3)
    for points, m in edges.values():
        for rows, _, across, t0, ds in points:
            dofs = (3 * rows[:, None] + rows3).ravel()
            a = across @ q[dofs].reshape(-1, 3)                          # (n, 3)
            g = np.sum(a * a, 1)
            force = m * np.cross(t0, a) / g[:, None]                     # (n, 3)
            f[dofs] += np.einsum("ni,nx,n->ix", across, force, ds).ravel()
            if stiffness:
                dg = m * (skew(t0) / g[:, None, None]
                          - 2.0 * np.cross(t0, a)[:, :, None] * a[:, None, :]
                          / (g * g)[:, None, None])
                blk = np.einsum("ni,nxy,nj,n->ixjy", across, dg, across, ds)
                k[np.ix_(dofs, dofs)] += blk.reshape(dofs.size, dofs.size)
    return (f, k) if stiffness else f


def _parameter_weights(model) -> np.ndarray:
    """Quadrature weights times cell sizes (ne, n): the parameter area element."""
    _, w = model.element.quadrature()
    return w[None] * np.prod(model.mesh.sizes, axis=1)[:, None]


def _tangents(model, q):
    x = model.G @ assembly.gather(model, q)
    n = model.element.n_gauss
    return x[:, :n], x[:, n:2 * n]


def pressure_force(model, q: np.ndarray, pressure: float) -> np.ndarray:
    """Generalized force (n_dof,) [N] of a follower pressure [Pa] at ``q``."""
    check_rectangles(model)
    a1, a2 = _tangents(model, q)
    normal = np.cross(a1, a2) * (pressure * _parameter_weights(model))[..., None]
    fe = np.einsum("egi,egx->eix", model.S, normal)
    return assembly.scatter(model, fe)


def pressure_blocks(model, q: np.ndarray, pressure: float) -> np.ndarray:
    """``d f / d q`` per element (ne, n_e, n_e) of :func:`pressure_force`.

    ``d(a1 x a2) = -[a2]x da1 + [a1]x da2`` with ``a1 = S_x e``, ``a2 = S_y e``.
    """
    check_rectangles(model)
    a1, a2 = _tangents(model, q)
    pw = pressure * _parameter_weights(model)
    sx, sy = model.Db[:, :, 0], model.Db[:, :, 1]                    # (ne, n, m)
    block = (np.einsum("egi,egxy,egj->eixjy", model.S, -skew(a2) * pw[..., None, None], sx)
             + np.einsum("egi,egxy,egj->eixjy", model.S, skew(a1) * pw[..., None, None], sy))
    ne, m = model.S.shape[0], model.S.shape[2]
    return block.reshape(ne, 3 * m, 3 * m)
