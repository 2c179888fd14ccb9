"""Derived quantities of a state: energies and support reactions."""
import numpy as np

from . import system


def kinetic_energy(model, v: np.ndarray) -> float:
    """``T = v^T M v / 2`` [J]."""
    return 0.5 * float(v @ (model.mass_matrix @ v))


def potential_energy(model, loading, q: np.ndarray) -> float:
    """Gravity potential ``V = -Q_g . q`` [J] (zero for ``q = 0``)."""
    return -float(loading.gravity_force @ q)


def energies(model, loading, q: np.ndarray, v: np.ndarray) -> dict:
    """Kinetic, strain (elements and springs) and gravity potential energy [J] of a state."""
    return {"kinetic": kinetic_energy(model, v),
            "strain": system.strain_energy(model, q),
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

    Returns
    -------
    dict
        ``"kinetic"`` T = v.M v / 2, ``"strain"`` U (elastic energy of the
        elements and springs), ``"potential"`` V = -Q_g . q (0 without
        gravity), each a float [J].

    Raises
    ------
    ValueError
        ``q`` or ``v`` not of shape (n_dof,).

    Notes
    -----
    The work of external loads depends on the load history; the
    integrators track it (``GeneralizedAlpha.work``, ``SimulationResult``).
    """
    from .loads import Loading
    q = np.asarray(q, dtype=float)
    v = np.zeros_like(q) if v is None else np.asarray(v, dtype=float)
    if q.shape != (model.n_dof,) or v.shape != (model.n_dof,):
        raise ValueError(f"q and v must have shape ({model.n_dof},), got {q.shape}, {v.shape}")
    return energies(model, Loading(model, gravity=gravity), q, v)


def constrained_part(model, residual: np.ndarray) -> np.ndarray:
    """``R = r - T (T^T T)^-1 T^T r`` (n_dof,): the part of a full residual the constraints carry.

    ``T (T^T T)^-1 T^T`` projects on the free directions (``T^T T = I``
    unless nodes are tied, :mod:`ancf_model.dofs`); ``R`` is ``r`` on every
    held coordinate, exactly 0 on free ones, at a clamp's slope the part of
    ``r`` normal to the slope (whose length is free), and at the two nodes
    of a joint (:func:`ancf_model.join`) the force of the joint on each body.
    """
    return residual - model.lift(model.project(residual, fixed=False))


def reactions(model, residual: np.ndarray) -> np.ndarray:
    """Support forces on the beam (n_nodes, dim) [N] from the full residual.

    With ``r = M a + Q_int - Q_ext`` evaluated over *all* coordinates, the
    support force ``R`` satisfies ``M a + Q_int = Q_ext + R``, i.e. ``R = r``
    on the held position coordinates (:func:`constrained_part`); it is zero
    on free ones: at free nodes, and in the free directions of a
    :class:`ancf_model.Fixed` support (a roller).
    """
    return model.nodal(constrained_part(model, residual))[0].copy()


def reaction_moments(model, q: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """Support moments on the beam [N m] at nodes with a held slope, zero elsewhere.

    The generalized reaction on a node's slope coordinates ``R``
    (:func:`constrained_part`: normal to ``r'`` at a clamp, with a part
    along ``r'`` at a driven clamp, which holds the stretch too) is the
    generalized force of the torque ``r' x R`` plus, along ``r'``, a force
    that does no rotation work (see :mod:`ancf_model.loads`: a torque
    ``T`` acts on the slope as ``(T x r') / |r'|^2``).  Returns (n_nodes,)
    about +z in 2D, (n_nodes, 3) in 3D (no torsion component: a cable
    carries none).  Clamps, driven clamps and :class:`ancf_model.Fixed`
    supports with slope components have moments.
    """
    if model.element.vectors_per_node != 1:  # plates: no nodal moments (yet)
        return np.zeros((model.n_nodes, 3))
    slope = model.nodal(q)[1]
    held = model.nodal(constrained_part(model, residual))[1]
    if model.dim == 2:
        return slope[:, 0] * held[:, 1] - slope[:, 1] * held[:, 0]
    return np.cross(slope, held)


def centerline(model, q, points_per_element: int = 8) -> np.ndarray:
    """Points on the deformed beam axis, interpolated by the Hermite shape functions.

    Beams only (a plate model is a ``ValueError``).

    Parameters
    ----------
    model : Model
    q : ndarray, shape (n_dof,)
        Coordinates (e.g. ``StaticResult.q`` or a row of ``SimulationResult.q``).
    points_per_element : int
        Intervals per element (>= 1, default 8): ``points_per_element + 1`` points on each.

    Returns
    -------
    ndarray, shape (n_points, dim)
        ``r(x)`` [m] element after element, in connectivity order; an element
        that does not start where the previous one ends (joined bodies, shuffled
        numbering) is preceded by a row of NaN, so that a plotted line breaks
        there.
    """
    from .elements.base import hermite
    from .mesh import BeamMesh
    from .validation import count, finite_array
    if not isinstance(model.mesh, BeamMesh):
        raise ValueError(f"centerline needs a beam model, got a {type(model.mesh).__name__}")
    n = count("points_per_element", points_per_element, 1)
    pos, slo = model.nodal(finite_array("q", q, model.n_dof))
    conn = model.mesh.connectivity
    shape = hermite(np.linspace(0.0, 1.0, n + 1), model.mesh.lengths, 0)
    nodal = np.stack((pos[conn[:, 0]], slo[conn[:, 0]], pos[conn[:, 1]], slo[conn[:, 1]]),
                     axis=1)
    points = np.einsum("epi,eid->epd", shape, nodal)
    pieces = [points[0]]
    gap = np.full((1, model.dim), np.nan)
    for e in range(1, conn.shape[0]):
        joined = conn[e, 0] == conn[e - 1, 1]
        pieces.append(points[e, 1:] if joined else np.vstack((gap, points[e])))
    return np.vstack(pieces)
