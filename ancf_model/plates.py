"""Thin Kirchhoff plates: meshes, edge supports and the public builder.

``rectangular_plate("plate48", length=a, width=b, thickness=h, nx, ny, ...)``
spans ``x`` in [0, a], ``y`` in [0, b] in the plane ``z = origin_z`` with
``nx x ny`` cells.  Nodes are numbered row by row (``node = j (nx + 1) + i``
for column ``i``, row ``j``) and carry ``(r, r_x, r_y, r_xy)`` (``plate48``)
or ``(r, r_x, r_y)`` (``plate36``).

Node sets: the edges ``"left"`` (x = 0), ``"right"`` (x = a), ``"bottom"``
(y = 0), ``"top"`` (y = b), ``"root"`` (the corner at the origin),
``"corners"`` (the four corners, counter-clockwise from the origin) and
``"tip"`` (the node at the centre of the right edge, for an even ``ny``; for an
odd ``ny`` no node lies there, and the mesh's point ``"tip"`` interpolates it
with the element's shape functions on the middle side: :meth:`Model.tip_point`).

Supports (``supports=``): an edge name maps to ``"free"``,
``"simply-supported"`` (positions fixed, so also the derivative of ``r``
along the edge) or ``"clamped"`` (positions and the slope across the edge
fixed; along the edge this fixes every nodal vector); a node index maps to
``"free"``, ``"pinned"`` (position) or ``"clamped"`` (every nodal vector).
Where two edges meet, the held components add up.
"""
from dataclasses import dataclass, field, replace

import numpy as np

from . import model as model_mod
from .attachments import resolve
from .elements.plate import PlateElement, acm_shape_functions
from .elements.triangle import TriangleElement
from .mesh import Mesh, check_connectivity, one_node
from .validation import count, positive, shown, vector

EDGE_KINDS = ("free", "simply-supported", "clamped")
NODE_KINDS = ("free", "pinned", "clamped")
ELEMENTS = {"plate48": PlateElement(),
            "plate36": PlateElement("plate36", 2, acm_shape_functions),
            "triangle27": TriangleElement(),
            "triangle27-specht": TriangleElement("triangle27-specht", basis="specht"),
            "triangle27-bciz": TriangleElement("triangle27-bciz", basis="bciz")}
_ALL = (0, 1, 2)
#: corner offsets of a rectangle element (counter-clockwise from (min x, min y))
CORNER_OFFSETS = ((0, 0), (1, 0), (1, 1), (0, 1))


@dataclass(frozen=True, eq=False)
class PlateMesh(Mesh):
    """A rectangular-cell plate mesh; ``sizes`` (n_elements, 2) are the cells' a, b [m].

    ``points`` names points between nodes: name -> (rows of ``q.reshape(-1, 3)``,
    shape-function weights), e.g. ``"tip"`` for an odd ``ny`` (:func:`tip_point`).
    """

    sizes: np.ndarray = None
    points: dict = field(default_factory=dict)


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
            "root": nodes[:1, 0],
            "corners": np.array([nodes[0, 0], nodes[0, -1], nodes[-1, -1], nodes[-1, 0]])}
    if ny % 2 == 0:
        sets["tip"] = nodes[ny // 2:ny // 2 + 1, -1]
    sizes = np.tile((length / nx, width / ny), (conn.shape[0], 1))
    return PlateMesh(pos, vectors, conn, sets, sizes)


#: step of the central difference for r_uv, relative to the parameter range
MIXED_STEP = 1e-4
#: complex-step size for r_u and r_v (exact to round-off for analytic surfaces)
COMPLEX_STEP = 1e-30


def _surface(surface, u, v) -> np.ndarray:
    """``surface(u, v)`` as a checked (..., 3) array (real or complex)."""
    try:
        out = np.asarray(surface(u, v))
    except (TypeError, ValueError, ArithmeticError) as err:
        raise ValueError(f"surface(u, v) failed: {type(err).__name__}: {err}") from None
    if out.shape != np.shape(u) + (3,):
        raise ValueError(f"surface(u, v) must return shape {np.shape(u) + (3,)} for u of "
                         f"shape {np.shape(u)}, got {out.shape}")
    return out


def _tangents(surface, u, v, du):
    """``r_u``, ``r_v`` by complex step and ``r_uv`` by central differences of ``r_v``."""
    h = COMPLEX_STEP
    r_u = _surface(surface, u + 1j * h, v + 0j).imag / h
    r_v = _surface(surface, u + 0j, v + 1j * h).imag / h
    d = MIXED_STEP * du
    r_uv = (_surface(surface, u + d + 0j, v + 1j * h).imag
            - _surface(surface, u - d + 0j, v + 1j * h).imag) / (2 * d * h)
    return r_u, r_v, r_uv


def surface_mesh(surface, u, v, nu, nv, n_vectors: int) -> PlateMesh:
    """A mesh of the parameter rectangle ``u x v`` mapped by ``surface`` (node sets as
    :func:`rectangle_mesh`; nodes on opposite edges are never merged)."""
    (u0, u1), (v0, v1) = u, v
    base = rectangle_mesh(u1 - u0, v1 - v0, nu, nv, np.array([u0, v0, 0.0]), n_vectors)
    uu, vv = base.positions[:, 0], base.positions[:, 1]
    pos = _surface(surface, uu, vv).real.astype(float)
    r_u, r_v, r_uv = _tangents(surface, uu, vv, u1 - u0)
    vectors = np.stack((r_u, r_v, r_uv)[:n_vectors], axis=1)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vectors))):
        raise ValueError("surface(u, v) must be finite, and analytic (it is differentiated "
                         "by complex step) on the parameter rectangle")
    if np.any(np.sum(np.cross(r_u, r_v) ** 2, axis=1) == 0.0):
        raise ValueError("surface(u, v) is degenerate (r_u x r_v = 0) at a node")
    return PlateMesh(pos, vectors, base.connectivity, base.node_sets, base.sizes)


#: relative tolerance (of the mesh's extent) for "on an edge" and "a rectangle"
NODE_TOL = 1e-9


def _edge_sets(xy: np.ndarray) -> dict:
    """Node sets of a mesh from its reference (x, y): the nodes on the lines x = min x
    (``"left"``), max x, min y, max y; ``"root"`` nearest (min x, min y), ``"tip"`` the
    node of ``"right"`` nearest its middle."""
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    tol = NODE_TOL * float(np.max(hi - lo))
    sets = {"left": np.flatnonzero(xy[:, 0] <= lo[0] + tol),
            "right": np.flatnonzero(xy[:, 0] >= hi[0] - tol),
            "bottom": np.flatnonzero(xy[:, 1] <= lo[1] + tol),
            "top": np.flatnonzero(xy[:, 1] >= hi[1] - tol)}
    sets["root"] = np.array([int(np.argmin(np.sum((xy - lo) ** 2, axis=1)))])
    right = sets["right"]
    middle = 0.5 * (xy[right, 1].min() + xy[right, 1].max())
    sets["tip"] = right[np.argmin(np.abs(xy[right, 1] - middle))][None]
    return sets


def nodes_mesh(element, positions, vectors, connectivity) -> PlateMesh:
    """A checked :class:`PlateMesh` through given nodes (see :func:`plate_from_nodes`)."""
    pos = np.array(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or not np.all(np.isfinite(pos)):
        raise ValueError(f"positions must be a finite array of shape (n_nodes, 3), got "
                         f"{shown(positions)}")
    nv = element.vectors_per_node
    vec = np.array(vectors, dtype=float)
    if vec.shape != (pos.shape[0], nv, 3) or not np.all(np.isfinite(vec)):
        raise ValueError(f"vectors must be a finite array of shape ({pos.shape[0]}, {nv}, 3) "
                         f"(r_x, r_y{', r_xy' if nv == 3 else ''} per node) for "
                         f"{element.name}, got shape {vec.shape}")
    conn = check_connectivity(connectivity, pos.shape[0], element.nodes_per_element)
    xy = pos[:, :2]
    tol = NODE_TOL * float(np.max(np.ptp(xy, axis=0)))
    corners = xy[conn]                                          # (ne, npe, 2)
    if element.nodes_per_element == 3:
        e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
        area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        bad = np.flatnonzero(area <= tol * tol)
        sizes = np.sqrt(np.abs(area))[:, None].repeat(2, axis=1)
        what = "a counter-clockwise triangle of positive area in (x, y)"
    else:
        sizes = corners[:, 2] - corners[:, 0]
        ideal = corners[:, :1] + np.array(CORNER_OFFSETS) * sizes[:, None]
        bad = np.flatnonzero(np.any(np.abs(corners - ideal) > tol, axis=(1, 2))
                             | np.any(sizes <= tol, axis=1))
        what = ("an axis-parallel rectangle in (x, y), counter-clockwise from its "
                "(min x, min y) corner (plate48 and plate36 are rectangles)")
    if bad.size:
        e = int(bad[0])
        raise ValueError(f"connectivity: element {e} (nodes {conn[e].tolist()}) must be {what}")
    return PlateMesh(pos, vec, conn, _edge_sets(xy), sizes)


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


def _edge(key: str) -> str:
    if key not in ("left", "right", "bottom", "top"):
        raise ValueError(f"support edge must be 'left', 'right', 'bottom' or 'top', "
                         f"got {key!r}")
    return key


def _held(kind: tuple, n_vectors: int) -> tuple:
    """A support given as held components per nodal vector, checked."""
    if len(kind) > n_vectors or not all(isinstance(p, tuple) and all(c in _ALL for c in p)
                                        for p in kind):
        raise ValueError(f"a support given as components must be up to {n_vectors} tuples "
                         f"(one per nodal vector r, r_x, r_y(, r_xy)) of axes in (0, 1, 2), "
                         f"got {kind!r}")
    return tuple(kind) + ((),) * (n_vectors - len(kind))


def parse_supports(supports, mesh, n_vectors: int = 4) -> dict:
    """``node -> held components per nodal vector`` (see the module docstring)."""
    out = {}
    items = sorted(dict(supports or {}).items(), key=lambda kv: not isinstance(kv[0], str))
    for key, kind in items:
        if isinstance(kind, tuple):   # held components per nodal vector, e.g. symmetry
            held = _held(kind, n_vectors)
            nodes = mesh.node_sets[_edge(key)] if isinstance(key, str) \
                else [one_node(key, mesh, "support node")]
        elif isinstance(key, str):
            _edge(key)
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


def mapped_plate(element: str, surface, *, u, v, nu, nv, thickness, youngs_modulus,
                 poisson_ratio, density, supports=None, damping=0.0) -> "model_mod.Model":
    """A plate whose stress-free reference is the surface ``surface(u, v)``.

    Parameters
    ----------
    element : {"plate48", "plate36"}
    surface : callable
        ``surface(u, v)`` -> points (..., 3) [m], broadcasting over arrays.  It is
        differentiated by complex step (``r_u``, ``r_v``; give an analytic
        function of complex arguments, e.g. numpy's) and ``r_uv`` by central
        differences of the complex-step ``r_v`` in ``u`` (step
        ``MIXED_STEP`` times the ``u`` range; error ~ 1e-8 relative).
    u, v : (float, float)
        Parameter ranges ``(u_min, u_max)``, ``(v_min, v_max)``; the edges
        ``"left"``/``"right"`` are ``u = u_min``/``u_max``, ``"bottom"``/``"top"``
        ``v = v_min``/``v_max``.  Nodes on opposite edges are never merged (a
        closed parametrisation keeps a slit).
    nu, nv : int
        Cells along u and v (>= 1 each).
    thickness, youngs_modulus, poisson_ratio, density, supports, damping
        As in :func:`rectangular_plate`; strains are measured in the
        parametric coordinates with the reference metric (see
        :meth:`ancf_model.elements.plate.PlateElement.constants`).

    Returns
    -------
    Model
        Frozen, stress free in the surface; node sets as :func:`rectangular_plate`'s
        with x, y read as u, v.  ValueError for a bad argument (named, with its
        range) and a non-finite or degenerate surface.
    """
    elem, values = _checked(element, thickness, youngs_modulus, poisson_ratio, density,
                            damping)
    nu, nv = _cells(nu, nv, ("nu", "nv"))
    ranges = []
    for name, r in (("u", u), ("v", v)):
        lo, hi = vector(name, r, 2)
        if not hi > lo:
            raise ValueError(f"{name} must be a range (min, max) with max > min, got {r!r}")
        ranges.append((lo, hi))
    mesh = surface_mesh(surface, ranges[0], ranges[1], nu, nv, elem.vectors_per_node)
    return _build(elem, mesh, values, supports)


def _cells(nx, ny, names=("nx", "ny")) -> tuple:
    """Checked cell counts of a structured plate mesh."""
    count(names[0], nx, 1)
    count(names[1], ny, 1)  # an odd ny: the tip is interpolated (:func:`tip_point`)
    return int(nx), int(ny)


def _checked(element, thickness, youngs_modulus, poisson_ratio, density, damping):
    """The element object and the validated material values of a plate builder."""
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {tuple(ELEMENTS)}, got {element!r}")
    nu = positive("poisson_ratio", poisson_ratio, "1", allow_zero=True)
    if nu >= 0.5:
        raise ValueError(f"poisson_ratio must be in [0, 0.5), got {poisson_ratio!r}")
    values = dict(youngs_modulus=positive("youngs_modulus", youngs_modulus, "Pa"),
                  poisson_ratio=nu, thickness=positive("thickness", thickness, "m"),
                  density=positive("density", density, "kg/m^3"),
                  damping=positive("damping", damping, "s", allow_zero=True))
    return ELEMENTS[element], values


def tip_point(elem, mesh) -> tuple:
    """The centre of the right edge between two nodes (odd ny): the rows of
    ``q.reshape(-1, 3)`` and the shape-function weights there, of the element side on
    the edge that joins its two middle nodes, at its midpoint (``element.edge_shapes``)."""
    right = mesh.node_sets["right"]
    middle = {int(right[len(right) // 2 - 1]), int(right[len(right) // 2])}
    nv = elem.vectors_per_node + 1
    for e, shape, *_ in elem.edge_shapes(mesh, "right", np.array([0.5])):
        nodes = mesh.connectivity[e]
        if middle <= set(int(n) for n in nodes):
            return (nv * nodes[:, None] + np.arange(nv)).ravel(), shape[0]
    raise ValueError("no element side joins the two middle nodes of the right edge")


def _build(elem, mesh, values, supports):
    if "tip" not in mesh.node_sets:
        mesh = replace(mesh, points={"tip": tip_point(elem, mesh)})
    material = {k: np.full(mesh.n_elements, v) for k, v in values.items()}
    return model_mod.from_parts(elem, "kirchhoff", mesh, material,
                                parse_supports(supports, mesh, elem.vectors_per_node + 1),
                                resolve(None, mesh.positions, None))


def rectangular_plate(element: str, *, length, width, thickness, nx, ny, youngs_modulus,
                      poisson_ratio, density, supports=None, origin=(0.0, 0.0, 0.0),
                      damping=0.0) -> "model_mod.Model":
    """A flat rectangular Kirchhoff plate (see the module docstring).

    Parameters
    ----------
    element : {"plate48", "plate36", "triangle27", "triangle27-specht", "triangle27-bciz"}
        The 48-DOF bicubic Hermite (BFS) or the 36-DOF 12-term (ACM) rectangle, or
        the 27-DOF triangle (each cell split along its (0, 0)-(a, b) diagonal):
        ``"triangle27"`` is the Specht-type triangle (``"triangle27-specht"``),
        ``"triangle27-bciz"`` the BCIZ one (see :mod:`ancf_model.elements.triangle`).
    length, width : float
        Extent a along x and b along y [m], > 0.
    thickness : float
        h [m], > 0.
    nx, ny : int
        Cells along x and y (>= 1 each; for an odd ``ny`` the tip, the centre of the
        right edge, is interpolated between nodes).
    youngs_modulus : float
        E [Pa], > 0.
    poisson_ratio : float
        nu [1], in [0, 0.5).
    density : float
        rho [kg/m^3], > 0.
    supports : dict, optional
        Edge names or node indices -> kinds (module docstring); default free.
    origin : sequence of 3 float, optional
        Position of the corner (0, 0) [m]; default the origin.
    damping : float, optional
        Kelvin-Voigt damping time mu [s], >= 0, on the membrane and bending strain
        rates (:meth:`~ancf_model.elements.plate.PlateElement.damping`); mode ``i``
        of the flat plate then has the damping ratio ``mu omega_i / 2``.  Default 0
        (undamped).

    Returns
    -------
    Model
        Frozen (mesh, constraint map, mass matrix, element tables assembled once),
        with the node sets of the module docstring.  A bad argument is a ValueError
        naming it and its allowed range.
    """
    elem, values = _checked(element, thickness, youngs_modulus, poisson_ratio, density,
                            damping)
    nx, ny = _cells(nx, ny)
    mesh = rectangle_mesh(positive("length", length, "m"), positive("width", width, "m"),
                          nx, ny, vector("origin", origin, 3), elem.vectors_per_node)
    if elem.nodes_per_element == 3:  # each cell into two triangles along its diagonal
        c = mesh.connectivity
        tri = np.stack((c[:, [0, 1, 2]], c[:, [0, 2, 3]]), axis=1).reshape(-1, 3)
        mesh = PlateMesh(mesh.positions, mesh.vectors, tri, mesh.node_sets,
                         np.repeat(mesh.sizes, 2, axis=0))
    return _build(elem, mesh, values, supports)


def plate_from_nodes(element: str, positions, vectors, connectivity, *, thickness,
                     youngs_modulus, poisson_ratio, density, supports=None,
                     damping=0.0) -> "model_mod.Model":
    """A plate through given nodes and reference nodal vectors: any mesh.

    Parameters
    ----------
    element : {"plate48", "plate36", "triangle27", "triangle27-specht", "triangle27-bciz"}
    positions : array_like, shape (n_nodes, 3)
        Reference node positions [m].  The element parameters are their
        ``(x, y)``: a flat plate in a plane z = const, or a surface z(x, y)
        whose reference nodal vectors give the slopes.
    vectors : array_like, shape (n_nodes, 3 or 2, 3)
        Reference ``(r_x, r_y, r_xy)`` (plate48) or ``(r_x, r_y)`` per node [1, 1/m]
        (a flat plate: ``e_x``, ``e_y`` and 0).
    connectivity : array_like of int, shape (n_elements, 4 or 3)
        plate48 and plate36: axis-parallel rectangles in (x, y) of any sizes,
        counter-clockwise from the (min x, min y) corner; triangle27: any
        triangles, counter-clockwise.
    thickness, youngs_modulus, poisson_ratio, density, supports, damping
        As in :func:`rectangular_plate`.  The edges ``"left"``, ``"right"``,
        ``"bottom"``, ``"top"`` are the nodes on the lines x = min x, x = max x,
        y = min y, y = max y of the reference; ``"root"`` is the node nearest
        (min x, min y), ``"tip"`` the node of ``"right"`` nearest its middle.

    Returns
    -------
    Model
        Frozen, stress free in the given reference; the node sets above.
        ValueError for arrays of the wrong shape or not finite, a connectivity the
        element cannot mesh (e.g. a clockwise cell) and other bad arguments.
    """
    elem, values = _checked(element, thickness, youngs_modulus, poisson_ratio, density,
                            damping)
    return _build(elem, nodes_mesh(elem, positions, vectors, connectivity), values, supports)
