"""The frozen :class:`Model`: mesh, material, supports and all precomputation.

Everything independent of the state is computed once here: quadrature
tables of shape-function derivatives per element, reference strains,
the constant mass matrix and the gravity / line-load maps, the support map
``q = q_fixed + T z`` and the reduced assembly pattern.
"""
import warnings
from dataclasses import dataclass
from types import ModuleType

import numpy as np
import scipy.sparse as sp

from . import assembly, constraints, dofs
from .validation import count, positive, vector
from .elements import KERNELS, STRAIN_MODELS
from .elements.base import N_GAUSS_AXIAL, N_GAUSS_BENDING, BeamElement, axial_strain, hermite
from .mesh import BeamMesh, mesh_from_nodes, straight_mesh
from .quadrature import gauss_unit
from .solvers import linear


class CurvedReferenceWarning(UserWarning):
    """A curved ``beam3d`` reference: no out-of-plane bending stiffness.

    The 3D element is a cable without torsion; its bending energy
    ``EI/2 (|k| - |k0|)^2`` sees only the magnitude of the curvature, so a
    curved reference has two zero-stiffness modes per element (bending out
    of the plane of curvature).  That is the correct limit of a curved rod
    whose torsional stiffness vanishes, not a defect of the discretisation.
    """


_MASS = np.array([[156, 22, 54, -13], [22, 4, 13, -3], [54, 13, 156, -22], [-13, -3, -22, 4]])
_MASS_POW = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])


@dataclass(frozen=True, eq=False)
class Model:
    """A beam model; immutable.  Build it with :func:`straight_beam` or
    :func:`beam_from_nodes`.

    Attributes
    ----------
    element : BeamElement
    strain : str
        ``"elastic-line"`` or ``"green"``.
    youngs_modulus, density, area, second_moment, damping : float
        E [Pa], rho [kg/m^3], A [m^2], I [m^4], damping time mu [s].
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
    youngs_modulus: float
    density: float
    area: float
    second_moment: float
    damping: float
    mesh: BeamMesh
    supports: tuple
    kernels: ModuleType
    q0: np.ndarray
    G: np.ndarray
    Gt: np.ndarray
    Db: np.ndarray
    w: np.ndarray
    eps0: np.ndarray
    k0: np.ndarray
    mass_matrix: sp.csr_matrix
    line_map: np.ndarray
    target: np.ndarray
    coef: np.ndarray
    q_fixed: np.ndarray
    T: sp.csr_matrix
    Tt: sp.csr_matrix
    pattern: assembly.Pattern
    mass_elements: np.ndarray
    element_index: np.ndarray
    G_dyn: np.ndarray
    G_dyn_t: np.ndarray
    hot: dict
    length: float
    free_rows: np.ndarray
    pattern_is_selection: bool
    free_slice: slice
    dof_index: np.ndarray
    chain: bool
    linear_solver: str
    prescribed: tuple
    prescribed_dofs: np.ndarray

    dim = property(lambda self: self.element.dim, doc="Space dimension (2 or 3).")
    n_nodes = property(lambda self: self.mesh.n_nodes, doc="Number of nodes.")
    n_elements = property(lambda self: self.mesh.n_elements, doc="Number of elements.")
    n_dof = property(lambda self: self.q0.size, doc="Number of coordinates.")
    n_red = property(lambda self: self.pattern.n_red, doc="Number of free coordinates.")
    n_gauss = (N_GAUSS_AXIAL, N_GAUSS_BENDING)
    EA = property(lambda self: self.youngs_modulus * self.area, doc="Axial stiffness [N].")
    EI = property(lambda self: self.youngs_modulus * self.second_moment,
                  doc="Bending stiffness [N m^2].")
    mass = property(lambda self: self.density * self.area * self.length, doc="Mass [kg].")
    root_node = property(lambda self: int(self.mesh.node_sets["root"][0]),
                         doc="Index of the root node (the mesh's node set ``\"root\"``).")
    tip_node = property(lambda self: int(self.mesh.node_sets["tip"][0]),
                        doc="Index of the tip node (the mesh's node set ``\"tip\"``).")

    def __repr__(self) -> str:
        """One line: element, strain, sizes, material [SI] and supports."""
        extra = f", damping={self.damping:.3g} s" if self.damping else ""
        shape = ", curved" if self.hot["curved"] else ""
        return (f"Model({self.element.name}, {self.strain}{shape}, {self.n_elements} elements, "
                f"{self.n_nodes} nodes, {self.n_dof} DOF ({self.n_red} free), "
                f"L={self.length:.6g} m, E={self.youngs_modulus:.3g} Pa, "
                f"rho={self.density:.6g} kg/m^3, A={self.area:.3g} m^2, "
                f"I={self.second_moment:.3g} m^4{extra}, supports={dict(self.supports)})")

    def gravity_force(self, gravity) -> np.ndarray:
        """Generalized gravity force ``Q_g = int rho A S^T g dx`` [N], (n_dof,)."""
        return self.density * self.area * (self.line_map @ np.asarray(gravity, dtype=float))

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

    def expand(self, z: np.ndarray) -> np.ndarray:
        """Full coordinates ``q = q_fixed + T z``."""
        return self.q_fixed + self.lift(z)

    def nodal(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split ``q`` into positions and slopes, each (n_nodes, dim)."""
        x = q.reshape(self.n_nodes, 2, self.dim)
        return x[:, 0], x[:, 1]


def _mass_elements(lengths: np.ndarray, dim: int, rho_a: float) -> np.ndarray:
    l = lengths[:, None, None]
    me = rho_a * l / 420.0 * _MASS[None] * l ** _MASS_POW[None]
    ne = lengths.size
    return np.einsum("eij,xy->eixjy", me, np.eye(dim)).reshape(ne, 4 * dim, 4 * dim)


def _line_map(lengths: np.ndarray, element_index: np.ndarray, dim: int,
              n_dof: int) -> np.ndarray:
    """``int S^T dx`` as (n_dof, dim): maps a load per length to nodal forces."""
    l = lengths
    ints = np.stack((l / 2, l * l / 12, l / 2, -l * l / 12), axis=1)  # (ne, 4)
    dofs_e = assembly.element_dofs(element_index, dim)                 # (ne, 4 dim)
    out = np.zeros((n_dof, dim))
    for axis in range(dim):  # load along `axis` acts on the DOFs of that axis
        np.add.at(out[:, axis], dofs_e[:, axis::dim], ints)
    return out


def _tables(mesh: BeamMesh) -> dict:
    """Shape-function derivatives at the (shared) Gauss points of every element."""
    x, w = gauss_unit(N_GAUSS_AXIAL)
    l = mesh.lengths
    d1, d2 = hermite(x, l, 1), hermite(x, l, 2)
    G = np.ascontiguousarray(np.concatenate((d1, d2), axis=1))
    # hot path: r', r'' and r (for the mass term)
    G_dyn = np.ascontiguousarray(np.concatenate((d1, d2, hermite(x, l, 0)), axis=1))
    index = (2 * mesh.connectivity[:, :, None] + np.arange(2)).reshape(-1, 4)
    return dict(G=G, Gt=np.ascontiguousarray(np.swapaxes(G, 1, 2)),
                G_dyn=G_dyn, G_dyn_t=np.ascontiguousarray(np.swapaxes(G_dyn, 1, 2)),
                element_index=index, Db=np.stack((d1, d2), axis=2),
                w=w[None] * l[:, None])


def _layout(mesh: BeamMesh, q0: np.ndarray, dim: int, supports: dict,
            element_index: np.ndarray) -> dict:
    """The support map, element DOFs, assembly pattern and linear-solver choice.

    The free coordinates are numbered node by node in a fill-reducing order
    (:func:`ancf_model.assembly.fill_order`); the chain ``0-1-2-...`` keeps
    the node order (its band is already minimal).
    """
    chain = mesh.is_chain
    order = None if chain else assembly.fill_order(mesh.connectivity, mesh.n_nodes)
    target, coef, q_fixed = dofs.reduction(q0, dim, constraints.kinds(supports, dim), order)
    prescribed, prescribed_dofs = constraints.prescribed_dofs(supports, dim)
    T = dofs.reduction_matrix(target, coef)
    rows = np.flatnonzero(target >= 0)
    selection = bool(np.all(coef[rows] == 1.0) and np.all(np.diff(target[rows]) == 1))
    contiguous = selection and rows.size and rows[-1] - rows[0] + 1 == rows.size
    dof_index = assembly.element_dofs(element_index, dim)
    pattern = assembly.make_pattern(dof_index, target, coef)
    for arr in (q_fixed, rows, dof_index, prescribed_dofs):
        arr.setflags(write=False)
    return dict(prescribed=prescribed, prescribed_dofs=prescribed_dofs, target=target, coef=coef, q_fixed=q_fixed, T=T, Tt=T.T.tocsr(), pattern=pattern,
                free_rows=rows, pattern_is_selection=selection,
                free_slice=slice(int(rows[0]), int(rows[-1]) + 1) if contiguous else None,
                dof_index=dof_index, chain=chain, linear_solver=linear.choose(pattern))


def _warn_if_curved_3d(dim: int, k0: np.ndarray) -> None:
    """Warn (:class:`CurvedReferenceWarning`) for a curved ``beam3d`` reference."""
    if dim == 3 and np.any(k0 != 0.0):
        warnings.warn("a curved beam3d reference has no out-of-plane bending stiffness "
                      "(a cable without torsion: two zero-stiffness modes per element); "
                      "static solves may find out-of-plane instabilities, and loads out "
                      "of the plane of curvature meet no bending resistance",
                      CurvedReferenceWarning, stacklevel=4)


def build_model(element: str, mesh: BeamMesh, youngs_modulus, density, area,
                second_moment, supports: dict, strain: str = "elastic-line",
                damping=0.0) -> Model:
    """Assemble a :class:`Model` from a mesh (see :func:`straight_beam`).

    ``mesh`` needs the node sets ``"root"`` and ``"tip"`` (as the meshes of
    :mod:`ancf_model.mesh` have); ``supports`` maps non-negative node
    indices to kinds.
    """
    if element not in KERNELS:
        raise ValueError(f"element must be one of {tuple(KERNELS)}, got {element!r}")
    if strain not in STRAIN_MODELS:
        raise ValueError(f"strain must be one of {STRAIN_MODELS}, got {strain!r}")
    kern = KERNELS[element]
    mat = dict(youngs_modulus=positive("youngs_modulus", youngs_modulus, "Pa"),
               density=positive("density", density, "kg/m^3"),
               area=positive("area", area, "m^2"),
               second_moment=positive("second_moment", second_moment, "m^4"),
               damping=positive("damping", damping, "s", allow_zero=True))
    dim = kern.ELEMENT.dim
    q0 = mesh.coordinates()
    tab = _tables(mesh)
    n = N_GAUSS_AXIAL
    x = tab["G"] @ q0.reshape(-1, dim)[tab["element_index"]]
    eps0 = axial_strain(x[:, :n], strain, 0)[0]
    k0 = kern.reference_curvature(x[:, :n], x[:, n:], strain)
    # a curvature below 1e-9 / l is round-off of a straight reference: make it
    # exactly zero, so that the 3D energy is the smooth |k|^2 / 2 there
    k0 = np.where(np.abs(k0) * mesh.lengths[:, None] < 1e-9, 0.0, k0)
    _warn_if_curved_3d(dim, k0)
    lay = _layout(mesh, q0, dim, supports, tab["element_index"])
    me = _mass_elements(mesh.lengths, dim, mat["density"] * mat["area"])
    rho_a, ea, ei = mat["density"] * mat["area"], mat["youngs_modulus"] * mat["area"], \
        mat["youngs_modulus"] * mat["second_moment"]
    # constants of the time-loop kernels (hot_stack)
    tab["hot"] = dict(ea_w=ea * tab["w"], ei_w2=2.0 * ei * tab["w"], rho_a_w=rho_a * tab["w"],
                      ea_w_one_eps0=ea * tab["w"] * (1.0 + eps0),
                      curved=bool(np.any(k0 != 0.0)))
    for arr in (q0, eps0, k0,
                *(v for v in tab["hot"].values() if isinstance(v, np.ndarray)),
                *(v for v in tab.values() if isinstance(v, np.ndarray))):
        arr.setflags(write=False)
    return Model(element=kern.ELEMENT, strain=strain, mesh=mesh,
                 supports=tuple(sorted(supports.items())), kernels=kern, q0=q0, eps0=eps0,
                 k0=k0, mass_matrix=assembly.global_csr(me, lay["dof_index"], q0.size),
                 line_map=_line_map(mesh.lengths, tab["element_index"], dim, q0.size),
                 mass_elements=me, length=float(np.sum(mesh.lengths)), **lay, **tab, **mat)


def straight_beam(element: str = "beam2d", *, length, n_elements, youngs_modulus, density,
                  area, second_moment, root: str = "clamped", origin=None, direction=None,
                  strain: str = "elastic-line", damping=0.0, supports=None) -> Model:
    """A straight, uniform beam.

    Parameters
    ----------
    element : {"beam2d", "beam3d"}
        Planar 8-DOF or spatial 12-DOF element.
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
        Support of the root node (node 0; see :mod:`ancf_model.dofs`).
    origin : sequence of float, optional
        Root position [m]; default the origin.
    direction : sequence of float, optional
        Beam direction (normalised here); default +x.
    strain : {"elastic-line", "green"}
        Strain model (see :mod:`ancf_model.elements.base`).
    damping : float
        Stiffness-proportional strain-rate damping time mu [s], >= 0.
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
                       damping)


def beam_from_nodes(element: str, positions, slopes, *, connectivity=None, youngs_modulus,
                    density, area, second_moment, root: str = "clamped",
                    strain: str = "elastic-line", damping=0.0, supports=None) -> Model:
    """A beam through given nodes: any (e.g. curved) stress-free reference.

    Parameters
    ----------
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

    The remaining parameters are as in :func:`straight_beam`.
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
                       damping)


def _element_dim(element) -> int:
    if element not in KERNELS:
        raise ValueError(f"element must be one of {tuple(KERNELS)}, got {element!r}")
    return KERNELS[element].ELEMENT.dim
