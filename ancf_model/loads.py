"""External loads: gravity, line loads, nodal forces and torques.

Generalized external force ``Q_ext(t, q) = Q_g + Q_p + P F(t) + Q_T(q)``:

* gravity ``Q_g = int rho A S^T g dx`` and a constant load per unit
  reference length ``Q_p = int S^T p dx`` (both constant);
* nodal forces ``F`` [N] act on the position DOFs of their nodes;
* nodal torques [N m] do virtual work through the slope rotation.  2D: a
  scalar ``T`` about +z, ``dtheta = (r'_x dr'_y - r'_y dr'_x) / |r'|**2``,
  so ``Q = T (-r'_y, r'_x) / |r'|**2`` (conservative, potential
  ``-T theta``).  3D: a vector ``T``, ``dphi = r' x dr' / |r'|**2`` gives
  ``Q = (T x r') / |r'|**2``; the component of ``T`` along ``r'`` (torsion)
  does no work on a cable.

Nodal loads are given as a dict ``node -> value`` (0-based; negative
indices count from the end of the node list, -1 the tip of a chain),
an array (n_nodes, dim) (torques in 2D: (n_nodes,)) or ``None``.

What the solvers see (:class:`Loading`): the nodal load values at a time
(:class:`NodalLoads`, opaque to them), the part of ``Q_ext`` independent of
``q`` (:meth:`Loading.independent_force`, gravity apart) and the part that
depends on ``q`` with its derivative (:meth:`Loading.dependent_force`,
:meth:`Loading.dependent_stiffness`: the torques today, follower loads
later).  No solver names a kind of load.
"""
from typing import NamedTuple, Optional

import numpy as np
import scipy.sparse as sp

from . import assembly, plate_loads
from .dofs import slope_dofs
from .validation import shown


def nodal_array(value, n_nodes: int, width: int, name: str) -> np.ndarray:
    """Normalise a nodal load to an array (n_nodes, width); ``width=0`` scalars."""
    shape = (n_nodes,) if width == 0 else (n_nodes, width)
    what = "a scalar" if width == 0 else f"a vector of {width} numbers"
    out = np.zeros(shape)
    if value is None:
        return out
    if isinstance(value, dict):
        for node, vec in value.items():
            if isinstance(node, bool) or not isinstance(node, (int, np.integer)) \
                    or not -n_nodes <= node < n_nodes:
                raise ValueError(f"{name}: node index must be an integer in "
                                 f"[{-n_nodes}, {n_nodes - 1}], got {node!r}")
            v = np.asarray(vec, dtype=float)
            if v.shape != shape[1:]:
                raise ValueError(f"{name}[{node}] must be {what}, got {vec!r}")
            out[node] += v
    else:
        out = np.array(value, dtype=float)
        if out.shape != shape:
            raise ValueError(f"{name} must be a dict or an array of shape {shape}, "
                             f"got shape {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def _number(value, name: str, unit: str) -> float:
    """A finite real number (ValueError naming ``name`` otherwise)."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        out = float("nan")
    if isinstance(value, (bool, np.bool_)) or not np.isfinite(out):
        raise ValueError(f"{name} must be a finite number [{unit}], got {shown(value)}")
    return out


def _vector(value, dim: int, name: str) -> np.ndarray:
    if value is None:
        return np.zeros(dim)
    v = np.asarray(value, dtype=float)
    if v.shape != (dim,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be {dim} finite numbers, got {value!r}")
    return v


def _loaded_slopes(model, q, torques):
    """(node, slope DOF indices, slope r', |r'|^2) of every node with a torque."""
    nodes = np.flatnonzero(torques if torques.ndim == 1 else np.any(torques, axis=1))
    for k in nodes:
        idx = slope_dofs(k, model.dim)
        s = q[idx]
        yield k, idx, s, s @ s


def torque_force(model, q: np.ndarray, torques: np.ndarray) -> np.ndarray:
    """Generalized force of nodal torques at ``q`` [N m on slope DOFs]."""
    out = np.zeros(q.size, dtype=q.dtype)
    for k, idx, s, g in _loaded_slopes(model, q, torques):
        if model.dim == 2:
            out[idx] = torques[k] * np.array([-s[1], s[0]]) / g
        else:
            out[idx] = np.cross(torques[k], s) / g
    return out


def torque_stiffness(model, q: np.ndarray, torques: np.ndarray):
    """Derivative ``dQ_T/dq`` as (indices, blocks) on the slope DOFs."""
    blocks = []
    for k, idx, s, g in _loaded_slopes(model, q, torques):
        if model.dim == 2:
            x, y = s
            b = torques[k] / g**2 * np.array([[2 * x * y, y * y - x * x],
                                              [y * y - x * x, -2 * x * y]])
        else:
            t = torques[k]
            cross = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
            b = cross / g - np.outer(np.cross(t, s), 2 * s) / g**2
        blocks.append((idx, b))
    return blocks


class NodalLoads(NamedTuple):
    """The load values a stepper holds at one time (and saves in its state).

    Attributes
    ----------
    forces : ndarray, shape (n_nodes, dim)
        Nodal forces [N].
    torques : ndarray, shape (n_nodes,) in 2D, (n_nodes, 3) in 3D
        Nodal torques [N m].
    pressure : ndarray, shape ()
        Plates: the follower pressure [Pa] (0 for beams).
    edge_loads : ndarray, shape (n_edges, dim)
        Plates: dead loads per unit reference edge length [N/m] on the edges of
        :func:`ancf_model.plate_loads.edges` in that order (none for beams).
    """

    forces: np.ndarray
    torques: np.ndarray
    pressure: np.ndarray
    edge_loads: np.ndarray


def same_loads(a: Optional[NodalLoads], b: Optional[NodalLoads]) -> bool:
    """Whether two :class:`NodalLoads` (or None) hold the same values."""
    if a is None or b is None:
        return a is b
    return all(np.array_equal(x, y) for x, y in zip(a, b))


class StepLoads(NamedTuple):
    """The loads of one time step at ``t_{n+1-alpha}`` (:meth:`Loading.step`).

    Attributes
    ----------
    values : NodalLoads
        The averaged nodal loads.
    applied : ndarray, shape (n_dof,), or None
        The applied force independent of ``q``, gravity apart [N] (None if zero).
    external : ndarray, shape (n_dof,)
        The external force independent of ``q``, gravity included [N].
    dependent : bool
        Whether a ``q``-dependent force (:meth:`Loading.dependent_force`) acts.
    """

    values: NodalLoads
    applied: Optional[np.ndarray]
    external: np.ndarray
    dependent: bool


class Loading:
    """All external loads of one analysis.

    Parameters
    ----------
    model : Model
    gravity : sequence of float, optional
        Gravitational acceleration g (dim,) [m/s^2].
    forces : dict, array or callable, optional
        Nodal forces [N]; a callable ``forces(t)`` returns a dict or array.
    torques : dict, array or callable, optional
        Nodal torques [N m] (2D scalars, 3D vectors); callable allowed.
    distributed : sequence of float, optional
        Load per unit reference length (beams) or area (plates) (dim,) [N/m, N/m^2].
    pressure : float, optional
        Plates: a follower pressure [Pa] on the current normal ``n = r_x x r_y /
        |r_x x r_y|`` (positive along ``+n``), see :mod:`ancf_model.plate_loads`.
    edge_loads : dict, optional
        Plates: ``{edge: (fx, fy, fz)}`` dead loads per unit reference edge length
        [N/m] on the edges ``"left"``, ``"right"``, ``"bottom"``, ``"top"``.
    edge_moments : dict, optional
        Plates: ``{edge: m}`` moments per unit reference edge length [N] about the
        edge's reference tangent (see :mod:`ancf_model.plate_loads`).
    """

    def __init__(self, model, gravity=None, forces=None, torques=None, distributed=None,
                 pressure=None, edge_loads=None, edge_moments=None):
        self.model = model
        self.gravity = _vector(gravity, model.dim, "gravity")
        self.gravity_force = model.gravity_force(self.gravity)
        self.line_force = model.line_map @ _vector(distributed, model.dim, "distributed")
        self._edge_maps = {}  # edge index -> (n_dof, dim), made when first loaded
        self.pressure, self.edge_loads = self._surface(pressure, edge_loads)
        self.edge_moments = {
            edge: (plate_loads.edge_points(model, edge),
                   _number(m, f"edge_moments[{edge!r}]", "N"))
            for edge, m in dict(edge_moments or {}).items()}
        self._forces_fn = forces if callable(forces) else None
        self._torques_fn = torques if callable(torques) else None
        self.forces = self._nodal_forces(None if callable(forces) else forces)
        self.torques = self._nodal_torques(None if callable(torques) else torques)
        self._step_cache = None

    @property
    def time_dependent(self) -> bool:
        """Whether forces or torques are callables of time."""
        return self._forces_fn is not None or self._torques_fn is not None

    def _surface(self, pressure, edge_loads) -> tuple:
        """The held pressure (0-d array) [Pa] and edge loads (n_edges, dim) [N/m]."""
        edges = plate_loads.edges(self.model)
        p = 0.0 if pressure is None else _number(pressure, "pressure", "Pa")
        out = np.zeros((len(edges), self.model.dim))
        if p or edge_loads:
            plate_loads.check_plate(self.model)
        for edge, value in dict(edge_loads or {}).items():
            if edge not in edges:
                raise ValueError(f"edge_loads: edge must be one of {edges}, got {edge!r}")
            out[edges.index(edge)] += _vector(value, self.model.dim, f"edge_loads[{edge!r}]")
        return np.array(p), out

    def set_surface(self, pressure=None, edge_loads=None) -> None:
        """Plates: hold a follower ``pressure`` [Pa] and the ``edge_loads`` ``{edge: (fx,
        fy, fz)}`` [N/m] (all edges: those not named carry none) constant; ``None`` keeps
        the one held.  Checked before anything changes."""
        p, e = self._surface(pressure, edge_loads)
        self.pressure = self.pressure if pressure is None else p
        self.edge_loads = self.edge_loads if edge_loads is None else e

    def _edge_force(self, edge_loads: np.ndarray) -> np.ndarray:
        """The generalized force (n_dof,) [N] of held edge loads (n_edges, dim) [N/m]."""
        out = np.zeros(self.model.n_dof)
        for k in np.flatnonzero(np.any(edge_loads, axis=1)):
            if k not in self._edge_maps:
                self._edge_maps[k] = plate_loads.edge_map(
                    self.model, plate_loads.edges(self.model)[k])
            out += self._edge_maps[k] @ edge_loads[k]
        return out

    def _nodal_forces(self, value) -> np.ndarray:
        return nodal_array(value, self.model.n_nodes, self.model.dim, "forces")

    def _nodal_torques(self, value) -> np.ndarray:
        width = 0 if self.model.dim == 2 else 3
        return nodal_array(value, self.model.n_nodes, width, "torques")

    def set_forces(self, forces) -> None:
        """Replace the nodal forces by constant values (dict or array) [N]."""
        self._forces_fn = None
        self.forces = self._nodal_forces(forces)

    def hold(self, values: NodalLoads) -> None:
        """Hold ``values`` as the constant nodal loads; time functions stay in force."""
        self.forces, self.torques, self.pressure, self.edge_loads = values

    @property
    def held(self) -> NodalLoads:
        """The constant loads (the nodal ones what time functions, if any, replace)."""
        return NodalLoads(self.forces, self.torques, self.pressure, self.edge_loads)

    def nodal_at(self, t: float) -> NodalLoads:
        """Nodal forces (n_nodes, dim) [N] and torques [N m] at time ``t`` [s]."""
        f = self._nodal_forces(self._forces_fn(t)) if self._forces_fn else self.forces
        m = self._nodal_torques(self._torques_fn(t)) if self._torques_fn else self.torques
        return NodalLoads(f, m, self.pressure, self.edge_loads)

    def independent_force(self, values: NodalLoads) -> np.ndarray:
        """The applied force of ``values`` independent of ``q`` (n_dof,) [N], no gravity:
        the line load, the edge loads and the nodal forces."""
        out = self.line_force.copy()
        if values.edge_loads.any():
            out += self._edge_force(values.edge_loads)
        out.reshape(self.model.n_nodes, -1, self.model.dim)[:, 0] += values.forces
        return out

    def depends_on_q(self, values: NodalLoads) -> bool:
        """Whether a load that depends on ``q`` acts (a torque, a follower pressure)."""
        return bool(values.torques.any()) or values.pressure != 0.0 \
            or bool(self.edge_moments)

    def held_dependent(self, values: Optional[NodalLoads] = None) -> Optional[NodalLoads]:
        """The ``q``-dependent loads of ``values`` (default: the held ones) whose load
        stiffness a reused iteration matrix carries, or None when none acts.

        Forces and edge loads (dead) are zero in it, and so are the torques while they
        are a function of time (their stiffness would change every step); the edge
        moments are the analysis' own.
        """
        v = self.held if values is None else values
        torques = v.torques if self._torques_fn is None else np.zeros_like(v.torques)
        if not (torques.any() or v.pressure != 0.0 or self.edge_moments):
            return None  # (what depends_on_q(out) says, without making out)
        out = NodalLoads(np.zeros_like(v.forces), torques, v.pressure,
                         np.zeros_like(v.edge_loads))
        return out if self.depends_on_q(out) else None

    def dependent_force(self, q: np.ndarray, values: NodalLoads) -> np.ndarray:
        """The applied force of ``values`` that depends on ``q`` (n_dof,) [N, N m]:
        the torques' (:func:`torque_force`) and the follower pressure's."""
        out = torque_force(self.model, q, values.torques)
        if values.pressure:
            out = out + plate_loads.pressure_force(self.model, q, float(values.pressure))
        if self.edge_moments:
            out = out + plate_loads.edge_moment(self.model, q, self.edge_moments)
        return out

    def dependent_stiffness(self, q: np.ndarray, values: NodalLoads):
        """``d(dependent_force)/dq`` (n_dof, n_dof) as a CSR matrix [N/m, N m], or None
        when no ``q``-dependent load acts (unsymmetric under 3D torques)."""
        blocks = torque_stiffness(self.model, q, values.torques)
        out = None
        if blocks:
            rows = np.concatenate([np.repeat(i, i.size) for i, _ in blocks])
            cols = np.concatenate([np.tile(i, i.size) for i, _ in blocks])
            vals = np.concatenate([b.ravel() for _, b in blocks])
            n = self.model.n_dof
            out = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        if values.pressure:
            kp = assembly.full_csr(self.model, plate_loads.pressure_blocks(
                self.model, q, float(values.pressure)))
            out = kp if out is None else out + kp
        if self.edge_moments:
            km = plate_loads.edge_moment(self.model, q, self.edge_moments, stiffness=True)[1]
            out = km if out is None else out + km
        return out

    def applied(self, q: np.ndarray, values: NodalLoads) -> np.ndarray:
        """External force other than gravity (n_dof,) [N], for ``values``, at ``q``."""
        return self.independent_force(values) + self.dependent_force(q, values)

    def step(self, earlier: NodalLoads, later: NodalLoads, alpha: float) -> StepLoads:
        """The loads of a time step, averaged as ``(1 - alpha) later + alpha earlier``.

        ``earlier``, ``later`` are the nodal loads at the step's start and end.  Cached
        while both are the same arrays as at the last call (constant loads), with
        the same ``alpha``.
        """
        key, cache = (*earlier, *later), self._step_cache
        if cache is not None and cache[2] == alpha and len(cache[0]) == len(key) \
                and all(x is y for x, y in zip(cache[0], key)):
            return cache[1]
        if all(x is y for x, y in zip(earlier, later)):
            mean = later
        else:
            mean = NodalLoads(*((1 - alpha) * b + alpha * a for a, b in zip(earlier, later)))
        applied = self.independent_force(mean)
        out = StepLoads(mean, applied if applied.any() else None,
                        self.gravity_force + applied, self.depends_on_q(mean))
        self._step_cache = (key, out, alpha)
        return out
