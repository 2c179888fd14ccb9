"""Thin Kirchhoff plates: meshes, edge supports and the public builder.

``rectangular_plate("plate48", length=a, width=b, thickness=h, nx, ny, ...)``
spans ``x`` in [0, a], ``y`` in [0, b] in the plane ``z = origin_z`` with
``nx x ny`` cells.  Nodes are numbered row by row (``node = j (nx + 1) + i``
for column ``i``, row ``j``) and carry ``(r, r_x, r_y, r_xy)`` (``plate48``)
or ``(r, r_x, r_y)`` (``plate36``).

Node sets: the edges ``"left"`` (x = 0), ``"right"`` (x = a), ``"bottom"``
(y = 0), ``"top"`` (y = b), ``"root"`` (the corner at the origin) and
``"tip"`` (the node at the centre of the right edge; ``ny`` must be even).

Supports (``supports=``): an edge name maps to ``"free"``,
``"simply-supported"`` (positions fixed, so also the derivative of ``r``
along the edge) or ``"clamped"`` (positions and the slope across the edge
fixed; along the edge this fixes every nodal vector); a node index maps to
``"free"``, ``"pinned"`` (position) or ``"clamped"`` (every nodal vector).
Where two edges meet, the held components add up.
"""
from dataclasses import dataclass

import numpy as np

from . import model as model_mod
from .attachments import resolve
from .elements.plate import PlateElement, acm_shape_functions
from .mesh import Mesh, one_node
from .validation import count, positive, vector

EDGE_KINDS = ("free", "simply-supported", "clamped")
NODE_KINDS = ("free", "pinned", "clamped")
ELEMENTS = {"plate48": PlateElement(),
            "plate36": PlateElement("plate36", 2, acm_shape_functions)}
_ALL = (0, 1, 2)


@dataclass(frozen=True, eq=False)
class PlateMesh(Mesh):
    """A rectangular-cell plate mesh; ``sizes`` (n_elements, 2) are the cells' a, b [m]."""

    sizes: np.ndarray = None


def rectangle_mesh(length, width, nx, ny, origin, n_vectors: int = 3) -> PlateMesh:
    """Nodes row by row, flat reference ``r_x = e_x``, ``r_y = e_y`` (``r_xy = 0``)."""
    x, y = np.linspace(0.0, length, nx + 1), np.linspace(0.0, width, ny + 1)
    gx, gy = np.meshgrid(x, y, indexing="xy")
    pos = np.stack((gx.ravel(), gy.ravel(), np.zeros(gx.size)), axis=1) + origin
    vectors = np.zeros((pos.shape[0], n_vectors, 3))
    vectors[:, 0, 0] = vectors[:, 1, 1] = 1.0
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    n0 = (j * (nx + 1) + i).ravel()
    conn = np.stack((n0, n0 + 1, n0 + nx + 2, n0 + nx + 1), axis=1)   # counter-clockwise
    nodes = np.arange(pos.shape[0]).reshape(ny + 1, nx + 1)
    sets = {"left": nodes[:, 0], "right": nodes[:, -1], "bottom": nodes[0], "top": nodes[-1],
            "root": nodes[:1, 0], "tip": nodes[ny // 2:ny // 2 + 1, -1]}
    sizes = np.tile((length / nx, width / ny), (conn.shape[0], 1))
    return PlateMesh(pos, vectors, conn, sets, sizes)


def _edge_held(edge: str, kind: str) -> tuple:
    """Held components per nodal vector (r, r_x, r_y, r_xy) of an edge support."""
    if kind == "free":
        return ((), (), (), ())
    along = 2 if edge in ("left", "right") else 1   # r_y along x = const, r_x along y = const
    if kind == "simply-supported":
        held = [_ALL, (), (), ()]
        held[along] = _ALL
        return tuple(held)
    return (_ALL,) * 4


def parse_supports(supports, mesh, n_vectors: int = 4) -> dict:
    """``node -> held components per nodal vector`` (see the module docstring)."""
    out = {}
    items = sorted(dict(supports or {}).items(), key=lambda kv: not isinstance(kv[0], str))
    for key, kind in items:
        if isinstance(key, str):
            if key not in ("left", "right", "bottom", "top"):
                raise ValueError(f"support edge must be 'left', 'right', 'bottom' or 'top', "
                                 f"got {key!r}")
            if kind not in EDGE_KINDS:
                raise ValueError(f"support of edge {key!r} must be one of {EDGE_KINDS}, "
                                 f"got {kind!r}")
            held, nodes = _edge_held(key, kind), mesh.node_sets[key]
        else:
            if kind not in NODE_KINDS:
                raise ValueError(f"support at node {key!r} must be one of {NODE_KINDS}, "
                                 f"got {kind!r}")
            held = {"free": ((),) * 4, "pinned": (_ALL, (), (), ()), "clamped": (_ALL,) * 4}[kind]
            nodes = [one_node(key, mesh, "support node")]
        held = held[:n_vectors]
        for node in map(int, nodes):
            old = out.get(node, ((),) * n_vectors)
            out[node] = tuple(tuple(sorted(set(o) | set(h))) for o, h in zip(old, held))
    return out


def rectangular_plate(element: str, *, length, width, thickness, nx, ny, youngs_modulus,
                      poisson_ratio, density, supports=None, origin=(0.0, 0.0, 0.0),
                      damping=0.0) -> "model_mod.Model":
    """A flat rectangular Kirchhoff plate (see the module docstring).

    Parameters
    ----------
    element : {"plate48", "plate36"}
        The 48-DOF bicubic Hermite (BFS) or the 36-DOF 12-term (ACM) rectangle.
    length, width : float
        Extent a along x and b along y [m], > 0.
    thickness : float
        h [m], > 0.
    nx, ny : int
        Cells along x (>= 1) and y (>= 2, even: a node at the centre of the right edge).
    youngs_modulus : float
        E [Pa], > 0.
    poisson_ratio : float
        nu [1], in [0, 0.5).
    density : float
        rho [kg/m^3], > 0.
    supports : dict, optional
        Edge names or node indices -> kinds (module docstring); default free.
    origin : sequence of 3 float
        Position of the corner (0, 0) [m].
    damping : float
        Must be 0 (plate damping is not available yet).
    """
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {tuple(ELEMENTS)}, got {element!r}")
    nx, ny = count("nx", nx, 1), count("ny", ny, 2)
    if ny % 2:
        raise ValueError(f"ny must be even (a node at the centre of the right edge, the "
                         f"tip), got {ny}")
    nu = positive("poisson_ratio", poisson_ratio, "1", allow_zero=True)
    if nu >= 0.5:
        raise ValueError(f"poisson_ratio must be in [0, 0.5), got {poisson_ratio!r}")
    if positive("damping", damping, "s", allow_zero=True) != 0.0:
        raise ValueError("damping must be 0 for plates: plate damping is not available yet")
    elem = ELEMENTS[element]
    mesh = rectangle_mesh(positive("length", length, "m"), positive("width", width, "m"),
                          nx, ny, vector("origin", origin, 3), elem.vectors_per_node)
    values = dict(youngs_modulus=positive("youngs_modulus", youngs_modulus, "Pa"),
                  poisson_ratio=nu, thickness=positive("thickness", thickness, "m"),
                  density=positive("density", density, "kg/m^3"), damping=0.0)
    material = {k: np.full(mesh.n_elements, v) for k, v in values.items()}
    return model_mod.from_parts(elem, "kirchhoff", mesh, material,
                                parse_supports(supports, mesh, elem.vectors_per_node + 1),
                                resolve(None, mesh.positions, None))
