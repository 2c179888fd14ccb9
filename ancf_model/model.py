"""The frozen :class:`Model` and the public model builders.

A model is a mesh with an element object (:mod:`ancf_model.elements`),
per-element material, supports and prescribed motion
(:mod:`ancf_model.constraints`), discrete parts
(:mod:`ancf_model.attachments`) and, for joined bodies
(:func:`ancf_model.join`), ties between nodes.  Everything independent of
the state is precomputed by :func:`ancf_model.layout.assemble`.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import assembly, attachments as parts_mod, constraints, layout
from .elements import ELEMENTS, STRAIN_MODELS
from .elements.base import N_GAUSS_AXIAL, N_GAUSS_BENDING
from .elements.beam import BeamElement, CurvedReferenceWarning
from .mesh import BeamMesh, mesh_from_nodes, one_node, straight_mesh
from .validation import count, positive, vector

__all__ = ["CurvedReferenceWarning", "Model", "beam_from_nodes", "build_model",
           "straight_beam"]


@dataclass(frozen=True, eq=False)
class Model:
    """A beam or plate model; immutable.  Build it with :func:`straight_beam`,
    :func:`beam_from_nodes`, :func:`rectangular_plate`, :func:`mapped_plate` or
    :func:`join`.

    Attributes
    ----------
    element : BeamElement
        The element object (metadata, tables, material law, mass).
    strain : str
        ``"elastic-line"`` or ``"green"``.
    youngs_modulus, density, area, second_moment, damping : float or None
        E [Pa], rho [kg/m^3], A [m^2], I [m^4], damping time mu [s] when
        every element has the same; None for joined bodies of different
        material (see ``material``).
    material : dict of str -> ndarray, shape (n_elements,)
        The same per element.
    attachments : tuple
        The :class:`~ancf_model.PointMass` and :class:`~ancf_model.Spring`
        objects given; ``parts`` holds them resolved to arrays.
    ties : tuple of (node_b, node_a, kind, scale)
        Nodes of joined bodies that share coordinates (see
        :func:`ancf_model.join`).
    force_scale : float
        A force [N] below which residuals count as small for the static
        solver: the largest ``EI / L^2`` of the model.
    mesh : BeamMesh
    supports : tuple of (node, kind)
        ``kind`` is ``"free"``, ``"pinned"``, ``"clamped"``, a
        :class:`~ancf_model.constraints.Fixed` or a
        :class:`~ancf_model.constraints.Prescribed`.
    length : float
        Reference length L [m].
    w : ndarray, shape (n_elements, n_gauss)
        Gauss weights times element lengths [m] (shared by all terms).
    free_rows : ndarray of int
        Full DOF indices that map to a free coordinate.
    pattern_is_selection : bool
        True when ``T`` only selects DOFs (no clamped slope direction).
    free_slice : slice or None
        The free DOFs as one contiguous block of identity columns of ``T``
        (free or pinned supports only), else None.
    element_index : ndarray of int, shape (n_elements, 4)
        Rows of ``q.reshape(-1, dim)`` of each element's ``(r_a, r'_a, r_b, r'_b)``.
    dof_index : ndarray of int, shape (n_elements, 4 dim)
        Global DOFs of each element.
    chain : bool
        Whether the connectivity is the chain ``0-1-2-...`` in order (the
        slicing fast path of :func:`ancf_model.assembly.scatter`).
    linear_solver : {"banded", "sparse"}
        How reduced matrices are stored and factored, chosen from the
        pattern (see :func:`ancf_model.solvers.linear.choose`).
    prescribed : tuple of (node, Prescribed)
        The driven nodes (see :mod:`ancf_model.constraints`), by node.
    prescribed_dofs : ndarray of int, shape (k,)
        Their driven coordinates, node by node: the position's and, for a
        driven clamp, the slope's.
    """

    element: BeamElement
    strain: str
    mesh: BeamMesh
    supports: tuple
    attachments: tuple
    q0: np.ndarray
    G: np.ndarray
    Gt: np.ndarray
    G_dyn: np.ndarray
    G_dyn_t: np.ndarray
    Db: np.ndarray
    S: np.ndarray
    w: np.ndarray
    element_index: np.ndarray
    eps0: np.ndarray
    k0: np.ndarray
    constants: dict
    material: dict
    parts: parts_mod.Parts
    ties: tuple
    mass_matrix: sp.csr_matrix
    mass_elements: np.ndarray
    length: float
    force_scale: float
    line_map: np.ndarray
    gravity_map: np.ndarray
    prescribed: tuple
    prescribed_dofs: np.ndarray
    target: np.ndarray
    coef: np.ndarray
    q_fixed: np.ndarray
    T: sp.csr_matrix
    Tt: sp.csr_matrix
    pattern: assembly.Pattern
    free_rows: np.ndarray
    pattern_is_selection: bool
    free_slice: slice
    dof_index: np.ndarray
    block_dofs: np.ndarray
    chain: bool
    column_norms: object
    linear_solver: str
    youngs_modulus: object = None
    density: object = None
    area: object = None
    second_moment: object = None
    damping: object = None
    poisson_ratio: object = None
    thickness: object = None

    dim = property(lambda self: self.element.dim, doc="Space dimension (2 or 3).")
    n_nodes = property(lambda self: self.mesh.n_nodes, doc="Number of nodes.")
    n_elements = property(lambda self: self.mesh.n_elements, doc="Number of elements.")
    n_dof = property(lambda self: self.q0.size, doc="Number of coordinates.")
    n_red = property(lambda self: self.pattern.n_red, doc="Number of free coordinates.")
    n_gauss = (N_GAUSS_AXIAL, N_GAUSS_BENDING)
    EA = property(lambda self: None if self.area is None else self.youngs_modulus * self.area,
                  doc="Axial stiffness [N] (None if it differs between elements).")
    EI = property(lambda self: None if self.second_moment is None
                  else self.youngs_modulus * self.second_moment,
                  doc="Bending stiffness [N m^2] (None if it differs between elements).")
    mass = property(lambda self: float(np.sum(self.constants["rho_a_w"])
                                       + np.sum(self.parts.masses)),
                    doc="Total mass [kg]: the bodies and the point masses.")
    root_node = property(lambda self: int(self.mesh.node_sets["root"][0]),
                         doc="Index of the root node (the mesh's node set ``\"root\"``).")

    @property
    def tip_node(self) -> int:
        """Index of the tip node (the mesh's node set ``"tip"``); ValueError when the tip
        lies between nodes (see :meth:`tip_point`)."""
        if "tip" not in self.mesh.node_sets:
            raise ValueError("the tip of this model lies between nodes (e.g. a plate with "
                             "an odd ny): use Model.tip_point")
        return int(self.mesh.node_sets["tip"][0])

    def tip_point(self, x) -> np.ndarray:
        """The tip's value of nodal coordinates ``x`` (n_dof,) or (..., n_dof).

        For ``q`` the tip position (dim,) or (..., dim) [m], for velocities its velocity
        [m/s]: the node of the node set ``"tip"``, else the mesh's point ``"tip"``
        interpolated by the element's shape functions (a plate's right-edge centre
        between two nodes).
        """
        x = np.asarray(x, dtype=float)
        rows = x.reshape(x.shape[:-1] + (-1, self.dim))
        if "tip" in self.mesh.node_sets:
            return rows[..., self.tip_node * (self.element.vectors_per_node + 1), :].copy()
        index, weights = self.mesh.points["tip"]  # a PlateMesh's
        return np.einsum("k,...kd->...d", weights, rows[..., index, :])

    def __repr__(self) -> str:
        """One line: element, strain, sizes, material [SI], supports and parts."""
        mat = self.material
        if "area" not in mat:
            return (f"Model({self.element.name}, {self.n_elements} elements, {self.n_nodes} "
                    f"nodes, {self.n_dof} DOF ({self.n_red} free), "
                    + ", ".join(f"{k}={_shown_range(v, u, '.4g')}" for (k, u), v in
                                zip(self.element.material_names.items(),
                                    (mat[k] for k in self.element.material_names)))
                    + f", supports: {len(self.supports)} nodes)")
        extra = f", damping={_shown_range(mat['damping'], 's', '.3g')}" \
            if np.any(mat["damping"]) else ""
        shape = ", curved" if self.constants["curved"] else ""
        parts = f", {len(self.attachments)} attachments" if self.attachments else ""
        ties = f", {len(self.ties)} ties" if self.ties else ""
        return (f"Model({self.element.name}, {self.strain}{shape}, {self.n_elements} elements, "
                f"{self.n_nodes} nodes, {self.n_dof} DOF ({self.n_red} free), "
                f"L={self.length:.6g} m, E={_shown_range(mat['youngs_modulus'], 'Pa', '.3g')}, "
                f"rho={_shown_range(mat['density'], 'kg/m^3', '.6g')}, "
                f"A={_shown_range(mat['area'], 'm^2', '.3g')}, "
                f"I={_shown_range(mat['second_moment'], 'm^4', '.3g')}{extra}, "
                f"supports={dict(self.supports)}{parts}{ties})")

    def edge_nodes(self, name: str) -> np.ndarray:
        """Node indices of the plate edge ``name`` (``"left"``, ``"right"``, ``"bottom"``,
        ``"top"``: u = u_min, u_max, v = v_min, v_max), ascending."""
        if name not in ("left", "right", "bottom", "top") or name not in self.mesh.node_sets:
            edges = [k for k in ("left", "right", "bottom", "top") if k in self.mesh.node_sets]
            raise ValueError(f"edge must be one of {edges} for this model, got {name!r}")
        return np.sort(np.asarray(self.mesh.node_sets[name], dtype=int))

    def gravity_force(self, gravity) -> np.ndarray:
        """Generalized gravity force ``Q_g = int rho A S^T g dx + sum m g`` [N], (n_dof,)."""
        return self.gravity_map @ np.asarray(gravity, dtype=float)

    def reduce(self, r: np.ndarray) -> np.ndarray:
        """Project a full vector on the free coordinates: ``T^T r``."""
        rows = self.free_rows
        if self.pattern_is_selection:
            return r[rows]
        return np.bincount(self.target[rows], weights=self.coef[rows] * r[rows],
                           minlength=self.n_red)

    def lift(self, z: np.ndarray) -> np.ndarray:
        """Full vector ``T z`` of free-coordinate values ``z``."""
        out = np.zeros(self.n_dof)
        rows = self.free_rows
        out[rows] = z[self.target[rows]] if self.pattern_is_selection \
            else self.coef[rows] * z[self.target[rows]]
        return out

    def project(self, q: np.ndarray, fixed: bool = True) -> np.ndarray:
        """Free coordinates ``z`` of a full vector: least squares of ``q = q_fixed + T z``.

        ``(T^T T)^-1 T^T (q - q_fixed)`` (without ``q_fixed`` for ``fixed=False``:
        velocities); ``T^T T`` is diagonal (each row of ``T`` has at most one
        entry) and the identity unless nodes are tied.
        """
        z = self.reduce(q - self.q_fixed if fixed else q)
        return z if self.column_norms is None else z / self.column_norms

    def expand(self, z: np.ndarray) -> np.ndarray:
        """Full coordinates ``q = q_fixed + T z``."""
        return self.q_fixed + self.lift(z)

    def nodal(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split ``q`` into positions (n_nodes, dim) and the other nodal vectors.

        Beams: the slopes (n_nodes, dim); plates: (n_nodes, n_vectors, dim).
        """
        nv = self.element.vectors_per_node
        x = q.reshape(self.n_nodes, nv + 1, self.dim)
        return x[:, 0], (x[:, 1] if nv == 1 else x[:, 1:])



def _shown_range(values: np.ndarray, unit: str, fmt: str) -> str:
    """``"2.1e+11 Pa"`` or, if the elements differ, ``"7e+10..2.1e+11 Pa"``."""
    lo, hi = np.min(values), np.max(values)
    return f"{lo:{fmt}}" + ("" if lo == hi else f"..{hi:{fmt}}") + f" {unit}"


def _uniform(material: dict) -> dict:
    """The user-facing scalars: each material value if all elements share it, else None."""
    return {k: float(v[0]) if np.all(v == v[0]) else None for k, v in material.items()}


def build_model(element: str, mesh: BeamMesh, youngs_modulus, density, area,
                second_moment, supports: dict, strain: str = "elastic-line",
                damping=0.0, attachments=None) -> Model:
    """Assemble a beam :class:`Model` from a mesh (see :func:`straight_beam`).

    Parameters
    ----------
    element : {"beam2d", "beam3d"}
        The beam element.
    mesh : BeamMesh
        Reference node positions, slopes and connectivity; it needs the node
        sets ``"root"`` and ``"tip"`` (as the meshes of :mod:`ancf_model.mesh`
        have).
    youngs_modulus, density, area, second_moment : float
        E [Pa], rho [kg/m^3], A [m^2] and I [m^4], each > 0.
    supports : dict
        Non-negative node index -> support kind (``"free"``, ``"pinned"``,
        ``"clamped"``, :class:`Fixed`, :class:`Prescribed`).
    strain : {"elastic-line", "green"}
        Strain model (see :mod:`ancf_model.elements.base`); default
        ``"elastic-line"``.
    damping : float
        Kelvin-Voigt strain-rate damping mu [s], >= 0; default 0.
    attachments : sequence, optional
        :class:`PointMass` and :class:`Spring` items, as in :func:`straight_beam`.

    Returns
    -------
    Model

    Raises
    ------
    ValueError
        An unknown element or strain model, a non-positive material value,
        a mesh that is not one unbranched chain, or a bad support.
    """
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {tuple(ELEMENTS)}, got {element!r}")
    if strain not in STRAIN_MODELS:
        raise ValueError(f"strain must be one of {STRAIN_MODELS}, got {strain!r}")
    values = dict(youngs_modulus=youngs_modulus, density=density, area=area,
                  second_moment=second_moment, damping=damping)
    material = {k: np.full(mesh.n_elements, positive(k, values[k], unit,
                                                      allow_zero=(k == "damping")))
                for k, unit in layout.MATERIAL.items()}
    parts = parts_mod.resolve(attachments, mesh.positions,
                              lambda key, what: one_node(key, mesh, what))
    return from_parts(ELEMENTS[element], strain, mesh, material, supports, parts,
                      tuple(attachments or ()))


def from_parts(element, strain, mesh, material, supports, parts, attachments=(),
               ties=()) -> Model:
    """A :class:`Model` from an element object and resolved parts (no input checks)."""
    fields = layout.assemble(element, strain, mesh, material, supports, parts, ties)
    return Model(attachments=tuple(attachments), **_uniform(fields["material"]), **fields)


def straight_beam(element: str = "beam2d", *, length, n_elements, youngs_modulus, density,
                  area, second_moment, root: str = "clamped", origin=None, direction=None,
                  strain: str = "elastic-line", damping=0.0, supports=None,
                  attachments=None) -> Model:
    """A straight, uniform beam.

    Parameters
    ----------
    element : {"beam2d", "beam3d"}
        Planar 8-DOF or spatial 12-DOF element (default ``"beam2d"``).
    length : float
        Length L [m], > 0.
    n_elements : int
        Number of equal elements, >= 1.
    youngs_modulus : float
        Young's modulus E [Pa], > 0.
    density : float
        Mass density rho [kg/m^3], > 0.
    area : float
        Cross-section area A [m^2], > 0.
    second_moment : float
        Second moment of area I [m^4], > 0.
    root : {"free", "pinned", "clamped"}
        Support of the root node (node 0; see :mod:`ancf_model.dofs`); default
        ``"clamped"``.
    origin : sequence of float, optional
        Root position [m]; default the origin.
    direction : sequence of float, optional
        Beam direction (normalised here); default +x.
    strain : {"elastic-line", "green"}
        Strain model (see :mod:`ancf_model.elements.base`); default
        ``"elastic-line"``.
    damping : float
        Stiffness-proportional strain-rate damping time mu [s], >= 0; default 0.
    supports : dict, optional
        Further supports ``node -> kind``: 0-based node indices, negative
        ones counting from the end of the node list as in Python (so -1 is
        the tip of a chain-numbered beam), or node-set names (``"root"``,
        ``"tip"``; an index entry overrides a set's).  A kind is ``"free"``,
        ``"pinned"``, ``"clamped"`` (see :mod:`ancf_model.dofs`), single
        components held, ``Fixed(position="y", slope="")`` (axes of ``r``
        and ``r'`` held at their reference values: ``Fixed(position="y")``
        is a roller that slides along x), or a prescribed motion
        ``Prescribed(position=f, velocity=df, acceleration=ddf)``, with
        ``slope=g`` (``slope_rate``, ``slope_acceleration``) a driven clamp
        (see :mod:`ancf_model.constraints`).  An entry for the root node
        overrides ``root``.
    attachments : sequence, optional
        Discrete parts at nodes: :class:`~ancf_model.PointMass` and
        :class:`~ancf_model.Spring` objects (see
        :mod:`ancf_model.attachments`); nodes as for ``supports``.

    Returns
    -------
    Model
        Frozen: mesh, element, constraint map, mass matrix and the element
        tables, assembled once.

    Raises
    ------
    ValueError
        A bad argument (the message names it, its value and the allowed range).
    """
    dim = _element_dim(element)
    length = positive("length", length, "m")
    n_elements = count("n_elements", n_elements, 1)
    origin = vector("origin", np.zeros(dim) if origin is None else origin, dim)
    unit = np.eye(dim)[0] if direction is None else direction
    direction = vector("direction", unit, dim, nonzero=True)
    mesh = straight_mesh(length, n_elements, origin, direction)
    return build_model(element, mesh, youngs_modulus, density, area, second_moment,
                       constraints.parse_supports(root, supports, mesh, dim), strain,
                       damping, attachments)


def beam_from_nodes(element: str, positions, slopes, *, connectivity=None, youngs_modulus,
                    density, area, second_moment, root: str = "clamped",
                    strain: str = "elastic-line", damping=0.0, supports=None,
                    attachments=None) -> Model:
    """A beam through given nodes: any (e.g. curved) stress-free reference.

    Parameters
    ----------
    element : {"beam2d", "beam3d"}
        Planar or spatial element; ``dim`` is 2 or 3.
    positions : array_like, shape (n_nodes, dim)
        Reference node positions [m], n_nodes >= 2.
    slopes : array_like, shape (n_nodes, dim)
        Reference slope vectors dr/dx [1]; unit tangents for an unstretched
        reference.  Element lengths are the arc lengths of the Hermite curve.
    connectivity : array_like of int, shape (n_nodes - 1, 2), optional
        Node indices ``(a, b)`` of each element, which runs from node ``a``
        to node ``b`` (default: the chain ``0-1-2-...``).  Any numbering of
        the nodes and any order of the elements give the same physics, but
        the elements must form one unbranched beam oriented from root to
        tip that uses every node (see :func:`ancf_model.mesh.beam_ends`):
        the root is the node that ends no element (its support is
        ``root``), the tip the node that starts none (``.tip`` of results).
    youngs_modulus, density, area, second_moment, root, strain, damping, supports, attachments
        As in :func:`straight_beam` (E [Pa], rho [kg/m^3], A [m^2], I [m^4], mu [s];
        defaults ``root="clamped"``, ``strain="elastic-line"``, ``damping=0``).

    Returns
    -------
    Model
        Stress free in the given reference (curved ``beam3d``: see
        :class:`CurvedReferenceWarning`).

    Raises
    ------
    ValueError
        Positions or slopes of the wrong shape or not finite, a connectivity
        that is not one unbranched chain from root to tip, or another bad
        argument (as for :func:`straight_beam`).
    """
    dim = _element_dim(element)
    pos = np.asarray(positions, dtype=float)
    slo = np.asarray(slopes, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != dim or pos.shape[0] < 2 or not np.all(np.isfinite(pos)):
        raise ValueError(f"positions must be a finite (n_nodes >= 2, {dim}) array, "
                         f"got shape {pos.shape}")
    if slo.shape != pos.shape or not np.all(np.isfinite(slo)) \
            or np.any(np.sum(slo * slo, axis=1) == 0.0):
        raise ValueError(f"slopes must be a finite, non-zero array of shape {pos.shape}, "
                         f"got shape {slo.shape}")
    mesh = mesh_from_nodes(pos, slo, connectivity)
    return build_model(element, mesh, youngs_modulus, density, area, second_moment,
                       constraints.parse_supports(root, supports, mesh, dim), strain,
                       damping, attachments)


def _element_dim(element) -> int:
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {tuple(ELEMENTS)}, got {element!r}")
    return ELEMENTS[element].dim
