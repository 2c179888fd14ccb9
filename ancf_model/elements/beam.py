"""The two-node cubic Hermite ANCF beam as an element object.

An element object carries everything that is specific to one element
type: its metadata (space and parametric dimension, nodes per element,
nodal vectors per node), its quadrature rule and shape-function tables,
the material law (the energy density with its gradient and Hessian, and
the strain-rate damping), and its mass and line-load integrals by
quadrature.  Assembly (:mod:`ancf_model.assembly`) only gathers element
coordinates through :attr:`tables` and scatters what the element returns,
so a new element type (a plate) plugs in by providing the same methods.

Generic kernel contract (``x = G @ e``: the kinematic quantities at the
quadrature points, ``G`` from :meth:`BeamElement.tables`, ``e`` the
element's nodal vectors (n_elements, n_vectors_e, dim)):

* :meth:`energy` returns the element energies, the *stack* ``s`` with
  ``f_e = G^T s`` (the element forces) and the quadrature-point Hessians
  ``h`` (already weighted) with ``K_e = D^T h D`` over the quantities
  ``D`` (``tables["Db"]``);
* :meth:`damping` returns the same two for the Kelvin-Voigt forces;
* :meth:`hot_stack` is the optional fused fast path (``M acc + dU/dq`` in
  one pass, tested equal to the generic path).

Conventions and strain models: :mod:`ancf_model.elements.base`.
"""
import warnings
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from ..quadrature import gauss_unit
from .base import N_GAUSS_AXIAL, axial_strain, hermite


class CurvedReferenceWarning(UserWarning):
    """A curved ``beam3d`` reference: no out-of-plane bending stiffness.

    The 3D element is a cable without torsion; its bending energy
    ``EI/2 (|k| - |k0|)^2`` sees only the magnitude of the curvature, so a
    curved reference has two zero-stiffness modes per element (bending out
    of the plane of curvature).  That is the correct limit of a curved rod
    whose torsional stiffness vanishes, not a defect of the discretisation.
    """


@dataclass(frozen=True)
class BeamElement:
    """A two-node cubic Hermite ANCF beam element (``beam2d``, ``beam3d``).

    Attributes
    ----------
    name : str
        ``"beam2d"`` or ``"beam3d"``.
    dim : int
        Space dimension (2 or 3).
    bending : module
        The bending measure: ``bending_energy``, ``reference_curvature``,
        ``curvature_gradient`` and the fast path ``hot_stack``.
    """

    name: str
    dim: int
    bending: ModuleType = field(repr=False, compare=False, default=None)
    #: parametric dimension of the element (1: a curve)
    parametric_dim = 1
    #: nodes per element
    nodes_per_element = 2
    #: nodal vectors per node besides the position (the slope ``r'``)
    vectors_per_node = 1
    #: Gauss points per element (shared by the axial, bending and mass terms)
    n_gauss = N_GAUSS_AXIAL

    @property
    def nodal_dofs(self) -> int:
        """DOFs per node: position and slope vector, ``2 * dim``."""
        return 2 * self.dim

    @property
    def element_dofs(self) -> int:
        """DOFs per element, ``4 * dim``."""
        return 4 * self.dim

    @property
    def dofnames(self) -> tuple[str, ...]:
        """Names of one node's DOFs, e.g. ``('x', 'y', 'dx', 'dy')``."""
        axes = "xyz"[: self.dim]
        return tuple(axes) + tuple("d" + c for c in axes)

    def singular_hint(self, constants: dict) -> str:
        """Why a tangent may be singular, for the static solver's message ("" if no hint)."""
        if self.name == "beam3d" and constants["curved"]:
            return (" (a curved beam3d reference has no out-of-plane bending stiffness: a "
                    "cable without torsion)")
        return ""

    def quadrature(self) -> tuple[np.ndarray, np.ndarray]:
        """Gauss points in [0, 1] and weights (summing to 1)."""
        return gauss_unit(self.n_gauss)

    def tables(self, mesh) -> dict:
        """Shape-function tables of every element at its Gauss points.

        Returns a dict of read-write arrays: ``G`` (ne, 2n, 4) mapping the
        element's nodal vectors ``(r_a, r'_a, r_b, r'_b)`` to ``r'``, ``r''``
        at the ``n`` points; ``Gt`` its transpose; ``G_dyn`` (ne, 3n, 4)
        adding ``r`` (the fast path's mass term) and ``G_dyn_t``; ``Db``
        (ne, n, 2, 4) the same as ``G`` per point; ``S`` (ne, n, 4) the
        shape functions; ``w`` (ne, n) the weights times the element
        lengths [m]; ``element_index`` (ne, 4) the rows of
        ``q.reshape(-1, dim)`` of each element's nodal vectors.
        """
        x, w = self.quadrature()
        l = mesh.lengths
        d0, d1, d2 = hermite(x, l, 0), hermite(x, l, 1), hermite(x, l, 2)
        G = np.ascontiguousarray(np.concatenate((d1, d2), axis=1))
        G_dyn = np.ascontiguousarray(np.concatenate((d1, d2, d0), axis=1))
        index = (2 * mesh.connectivity[:, :, None] + np.arange(2)).reshape(-1, 4)
        return dict(G=G, Gt=np.ascontiguousarray(np.swapaxes(G, 1, 2)), G_dyn=G_dyn,
                    G_dyn_t=np.ascontiguousarray(np.swapaxes(G_dyn, 1, 2)),
                    element_index=index, Db=np.stack((d1, d2), axis=2), S=d0,
                    w=w[None] * l[:, None])

    #: whether :meth:`hot_stack` (the fused fast path) exists
    fused = True

    def length_scale(self, mesh) -> float:
        """The beam's reference length [m] (sum of the element arc lengths)."""
        return float(np.sum(mesh.lengths))

    def force_scale(self, material: dict, length: float) -> float:
        """A force [N] for the static solver's residual test: the largest ``EI / L^2``."""
        ei = np.asarray(material["youngs_modulus"]) * np.asarray(material["second_moment"])
        return float(np.max(ei)) / length**2

    def areal_density(self, material: dict) -> np.ndarray:
        """Mass per unit reference length ``rho A`` [kg/m] per element."""
        return np.asarray(material["density"]) * np.asarray(material["area"])

    def reference(self, x: np.ndarray, strain: str, mesh) -> tuple:
        """Reference strains ``eps0`` and curvatures ``k0``, each (ne, n).

        ``x = G @ e0`` of the reference; a curvature below ``1e-9 / l`` is
        round-off of a straight reference and is made exactly zero (so that
        the 3D energy is the smooth ``|k|^2 / 2`` there).  A curved ``beam3d``
        reference warns (:class:`CurvedReferenceWarning`).
        """
        n = self.n_gauss
        eps0 = axial_strain(x[:, :n], strain, 0)[0]
        k0 = self.bending.reference_curvature(x[:, :n], x[:, n:], strain)
        k0 = np.where(np.abs(k0) * mesh.lengths[:, None] < 1e-9, 0.0, k0)
        if self.name == "beam3d" and np.any(k0 != 0.0):
            warnings.warn("a curved beam3d reference has no out-of-plane bending stiffness "
                          "(a cable without torsion: two zero-stiffness modes per element); "
                          "static solves may find out-of-plane instabilities, and loads out "
                          "of the plane of curvature meet no bending resistance",
                          CurvedReferenceWarning, stacklevel=6)
        return eps0, k0

    def constants(self, material: dict, w: np.ndarray, eps0: np.ndarray,
                  k0: np.ndarray) -> dict:
        """Quadrature-point constants of the law, each (ne, n) [SI].

        ``material`` holds per-element arrays (ne,) ``youngs_modulus``,
        ``density``, ``area``, ``second_moment``, ``damping``.
        """
        col = {k: np.asarray(v, dtype=float)[:, None] for k, v in material.items()}
        ea, ei = col["youngs_modulus"] * col["area"], col["youngs_modulus"] * col["second_moment"]
        mu = col["damping"]
        return dict(ea_w=ea * w, ei_w=ei * w, ei_w2=2.0 * ei * w,
                    rho_a_w=col["density"] * col["area"] * w,
                    ea_w_one_eps0=ea * w * (1.0 + eps0),
                    mu_ea_w=mu * ea * w, mu_ei_w=mu * ei * w,
                    curved=bool(np.any(k0 != 0.0)), damped=bool(np.any(mu > 0.0)))

    def energy(self, model, x: np.ndarray, order: int = 1) -> tuple:
        """Strain energy per element, force stack and point Hessians.

        ``U = 1/2 int (EA (eps - eps0)^2 + EI (k - k0)^2) dx``.  Returns
        ``energy`` (ne,) [J]; for ``order >= 1`` the stack (ne, 2n, dim)
        with ``f_e = Gt @ stack``; for ``order >= 2`` the weighted Hessians
        (ne, n, 2 dim, 2 dim) with respect to ``(r', r'')``.
        """
        n, c, d = self.n_gauss, model.constants, self.dim
        a, b = x[:, :n], x[:, n:]
        ax = axial_strain(a, model.strain, order)
        de = ax[0] - model.eps0
        bend = self.bending.bending_energy(a, b, model.k0, model.strain, order)
        energy = 0.5 * np.sum(c["ea_w"] * de * de, axis=1) + np.sum(c["ei_w"] * bend[0], axis=1)
        if order == 0:
            return (energy,)
        gb = c["ei_w"][..., None] * bend[1]
        stack = np.concatenate(((c["ea_w"] * de)[..., None] * ax[1] + gb[..., :d], gb[..., d:]),
                               axis=1)
        if order == 1:
            return energy, stack
        h = c["ei_w"][..., None, None] * bend[2]
        h[..., :d, :d] += c["ea_w"][..., None, None] * (
            ax[1][..., :, None] * ax[1][..., None, :] + de[..., None, None] * ax[2])
        return energy, stack, h

    def damping(self, model, x: np.ndarray, xv: np.ndarray, matrix: bool = False) -> tuple:
        """Strain-rate (Kelvin-Voigt) damping: force stack and point Hessians.

        ``Q_d = mu int (EA eps_dot grad(eps) + EI k_dot . grad(k)) dx`` with
        the damping time ``mu`` [s] per element; ``x``, ``xv`` are ``G @ e``
        of the coordinates and the velocities.  Returns the stack and, with
        ``matrix``, the weighted point matrices of ``C`` (else None).
        """
        n, c, d = self.n_gauss, model.constants, self.dim
        a, b, va = x[:, :n], x[:, n:], xv[:, :n]
        grad_e = axial_strain(a, model.strain, 1)[1]
        grad_k = self.bending.curvature_gradient(a, b, model.strain)  # (ne, n, nc, 2d)
        ea_w, ei_w = c["mu_ea_w"], c["mu_ei_w"]
        e_dot = np.sum(grad_e * va, axis=-1)
        k_dot = np.einsum("egcx,egx->egc", grad_k, np.concatenate((va, xv[:, n:]), axis=-1))
        gb = ei_w[..., None] * np.einsum("egc,egcx->egx", k_dot, grad_k)
        stack = np.concatenate(((ea_w * e_dot)[..., None] * grad_e + gb[..., :d], gb[..., d:]),
                               axis=1)
        if not matrix:
            return stack, None
        h = ei_w[..., None, None] * np.einsum("egcx,egcy->egxy", grad_k, grad_k)
        h[..., :d, :d] += ea_w[..., None, None] * grad_e[..., :, None] * grad_e[..., None, :]
        return stack, h

    def hot_stack(self, model, x: np.ndarray) -> np.ndarray:
        """The fused fast path: stack of ``M acc + dU/dq`` (see the module docstring)."""
        return self.bending.hot_stack(model, x)

    def mass(self, tables: dict, rho_a_w: np.ndarray) -> np.ndarray:
        """Consistent element mass matrices (ne, 4 dim, 4 dim) [kg] by quadrature.

        ``M_e = int rho A S^T S dx``; the 5-point rule is exact for the
        degree-6 integrand.
        """
        s = tables["S"]
        me = np.einsum("eg,egi,egj->eij", rho_a_w, s, s)
        me = 0.5 * (me + np.swapaxes(me, 1, 2))  # exactly symmetric (einsum's sums are not)
        ne = me.shape[0]
        return np.einsum("eij,xy->eixjy", me, np.eye(self.dim)).reshape(
            ne, 4 * self.dim, 4 * self.dim)

    def line_integrals(self, tables: dict) -> np.ndarray:
        """``int S_i dx`` (ne, 4) [m, m^2]: a load per length -> nodal vectors."""
        return np.einsum("eg,egi->ei", tables["w"], tables["S"])
