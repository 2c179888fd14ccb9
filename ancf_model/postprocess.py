"""Derived quantities of a state: energies and support reactions."""
import numpy as np

from . import assembly
from .dofs import position_dofs, slope_dofs


def kinetic_energy(model, v: np.ndarray) -> float:
    """``T = v^T M v / 2`` [J]."""
    return 0.5 * float(v @ (model.mass_matrix @ v))


def potential_energy(model, loading, q: np.ndarray) -> float:
    """Gravity potential ``V = -Q_g . q`` [J] (zero for ``q = 0``)."""
    return -float(loading.gravity_force @ q)


def energies(model, loading, q: np.ndarray, v: np.ndarray) -> dict:
    """Kinetic, strain and gravity potential energy [J] of a state."""
    return {"kinetic": kinetic_energy(model, v),
            "strain": assembly.strain_energy(model, q),
            "potential": potential_energy(model, loading, q)}


def state_energies(model, q, v=None, gravity=None) -> dict:
    """Energies of any state: kinetic, strain and gravity potential [J].

    Parameters
    ----------
    model : Model
    q : ndarray, shape (n_dof,)
        Coordinates, e.g. ``StaticResult.q`` or a row of ``SimulationResult.q``.
    v : ndarray, shape (n_dof,), optional
        Velocities [m/s, 1/s] (default: at rest).
    gravity : sequence of float, optional
        Gravitational acceleration (dim,) [m/s^2] for the potential ``-Q_g . q``.

    The work of external loads depends on the load history; the
    integrators track it (``GeneralizedAlpha.work``, ``SimulationResult``).
    """
    from .loads import Loading
    q = np.asarray(q, dtype=float)
    v = np.zeros_like(q) if v is None else np.asarray(v, dtype=float)
    if q.shape != (model.n_dof,) or v.shape != (model.n_dof,):
        raise ValueError(f"q and v must have shape ({model.n_dof},), got {q.shape}, {v.shape}")
    return energies(model, Loading(model, gravity=gravity), q, v)


def supported_nodes(model) -> np.ndarray:
    """Indices of nodes whose position is prescribed."""
    return np.array([n for n, kind in model.supports if kind != "free"], dtype=int)


def reactions(model, residual: np.ndarray) -> np.ndarray:
    """Support forces on the beam (n_nodes, dim) [N] from the full residual.

    With ``r = M a + Q_int - Q_ext`` evaluated over *all* coordinates, the
    support force ``R`` satisfies ``M a + Q_int = Q_ext + R``, i.e. ``R = r``
    on the prescribed position coordinates; it is zero at other nodes.
    """
    out = np.zeros((model.n_nodes, model.dim))
    for node in supported_nodes(model):
        out[node] = residual[position_dofs(node, model.dim)]
    return out


def reaction_moments(model, q: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """Support moments on the beam [N m] at clamped nodes, zero elsewhere.

    A clamp fixes the slope direction; its generalized reaction ``R = r``
    on the slope coordinates is normal to the slope ``r'`` (the slope length
    is free), and it is the generalized force of the torque ``r' x R``
    (see :mod:`ancf_model.loads`: a torque ``T`` acts on the slope as
    ``(T x r') / |r'|^2``).  Returns (n_nodes,) about +z in 2D,
    (n_nodes, 3) in 3D (no torsion component: a cable carries none).
    """
    d = model.dim
    out = np.zeros(model.n_nodes) if d == 2 else np.zeros((model.n_nodes, 3))
    for node in (n for n, kind in model.supports if kind == "clamped"):
        s, r = q[slope_dofs(node, d)], residual[slope_dofs(node, d)]
        out[node] = s[0] * r[1] - s[1] * r[0] if d == 2 else np.cross(s, r)
    return out
