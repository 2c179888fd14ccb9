"""Supports and prescribed motion: ``q = q_p(t) + T z``.

The support kinds ``"free"``, ``"pinned"`` and ``"clamped"`` are described
in :mod:`ancf_model.dofs`.  A :class:`Prescribed` support drives a node's
*position* along a given path ``r(t)`` and leaves its slope free (a driven
pin): the node's position coordinates are removed from the unknowns like
those of a pinned node, and ``q_p(t)`` holds ``r(t)`` there.  The solvers
use the prescribed velocity and acceleration as well:

* generalized-alpha (:class:`ancf_model.GeneralizedAlpha`) sets ``q``,
  ``v`` and ``a`` of the prescribed coordinates to ``r(t)``, ``r'(t)``,
  ``r''(t)`` at every time level; their inertia ``M_fp a_p`` and, with
  damping, their strain rate enter the balance of the free coordinates,
  which are integrated as before (the iteration matrix is unchanged, only
  free coordinates are unknowns);
* :func:`ancf_model.solve_static` uses ``r(t)`` at its ``t`` (default 0);
* the support reaction (``GeneralizedAlpha.reaction()``) is the force the
  drive exerts on the beam, inertia of the driven node included; its work
  is part of the integrator's ``work`` (the energy balance).

Omitted derivatives.  ``velocity`` and ``acceleration`` default to a
derivative of the next lower function that *is* given, by central
differences: ``(f(t + d) - f(t - d)) / 2d`` with ``d = DIFF_STEP * max(1,
|t|)`` [s].  They are not held at zero: a drive that moves without
velocity and acceleration would be inconsistent (the node would jump each
step, and the inertia of the driven motion would be missing).  The step
``DIFF_STEP = 1e-4`` s balances truncation ``d^2 |f'''| / 6`` (relative
``(w d)^2 / 6`` = 2e-7 for a motion of w = 10 rad/s, applied twice for an
acceleration from positions) against round-off ``eps |f| / d^2`` (2e-8
m/s^2 per metre of position).  Give the derivatives when they are known.

The functions are configuration, not state: a saved integrator state
(``get_state``) holds ``q, v, a`` with the prescribed values of its time,
and ``set_state`` keeps the functions (as for the time functions of loads).
"""
import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from . import dofs
from .validation import shown

#: central-difference step for omitted derivatives, times max(1, |t|) [s]
DIFF_STEP = 1e-4


@dataclass(frozen=True)
class Prescribed:
    """A support that moves a node along a path: ``r(t)`` [m].

    Parameters
    ----------
    position : callable
        ``position(t)`` -> the node's position (dim,) [m] at time ``t`` [s].
    velocity : callable, optional
        ``velocity(t)`` -> dr/dt (dim,) [m/s]; default: central differences
        of ``position`` (see :mod:`ancf_model.constraints`).
    acceleration : callable, optional
        ``acceleration(t)`` -> d2r/dt2 (dim,) [m/s^2]; default: central
        differences of ``velocity`` (given or differenced).
    slope : None
        Reserved for a driven clamp (a slope direction function); not
        available yet: anything but None is a ValueError.
    """

    position: Callable
    velocity: Optional[Callable] = None
    acceleration: Optional[Callable] = None
    slope: Optional[Callable] = None

    def __post_init__(self):
        for name in ("position", "velocity", "acceleration"):
            fn = getattr(self, name)
            if not (callable(fn) or (fn is None and name != "position")):
                raise ValueError(f"Prescribed: {name} must be a callable of t, got {shown(fn)}")
        if self.slope is not None:
            raise ValueError("Prescribed: slope direction functions (a driven clamp) are not "
                             f"available yet, got slope={shown(self.slope)}")

    def __repr__(self) -> str:
        given = [n for n in ("velocity", "acceleration") if getattr(self, n) is not None]
        return "Prescribed(position" + "".join(f", {n}" for n in given) + ")"

    def evaluate(self, t: float, dim: int) -> tuple:
        """Position [m], velocity [m/s] and acceleration [m/s^2] at ``t``, each (dim,).

        ValueError (naming the function, ``t`` and the value) when a function
        returns something that is not ``dim`` finite numbers.
        """
        x = _value(self.position, "position", t, dim)
        v = _derivative(self.position, "position", t, dim) if self.velocity is None \
            else _value(self.velocity, "velocity", t, dim)
        if self.acceleration is not None:
            a = _value(self.acceleration, "acceleration", t, dim)
        elif self.velocity is not None:
            a = _derivative(self.velocity, "velocity", t, dim)
        else:
            a = _second_derivative(self.position, t, dim)
        return x, v, a


def _value(fn, name: str, t: float, dim: int) -> np.ndarray:
    try:
        out = np.asarray(fn(t), dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"prescribed {name}({t!r}) failed: {type(err).__name__}: {err}") \
            from None
    if out.shape != (dim,) or not np.all(np.isfinite(out)):
        raise ValueError(f"prescribed {name}({t!r}) must return {dim} finite numbers, "
                         f"got {shown(out.tolist() if out.ndim else float(out))}")
    return out


def _step(t: float) -> tuple:
    """``t - d, t + d`` and the exact spacing ``t_+ - t_-`` [s]."""
    d = DIFF_STEP * max(1.0, abs(t))
    lo, hi = t - d, t + d
    return lo, hi, hi - lo


def _derivative(fn, name, t, dim) -> np.ndarray:
    lo, hi, span = _step(t)
    return (_value(fn, name, hi, dim) - _value(fn, name, lo, dim)) / span


def _second_derivative(fn, t, dim) -> np.ndarray:
    lo, hi, span = _step(t)
    mid = _value(fn, "position", t, dim)
    return (_value(fn, "position", hi, dim) - 2.0 * mid
            + _value(fn, "position", lo, dim)) / (0.25 * span * span)


def parse_supports(root: str, supports, mesh, dim: int) -> dict:
    """``node -> kind | Prescribed`` with non-negative nodes.

    Keys are node indices (negative ones count from the end of the node
    list) or names of the mesh's node sets (``"root"``, ``"tip"``): a kind
    given for a set applies to each of its nodes, and an entry for a node
    index overrides it.  ``root`` applies to the root node unless
    ``supports`` names it.  A :class:`Prescribed` support is checked at
    ``t = 0`` (ValueError if its functions do not give ``dim`` finite
    numbers there); on a node set it needs a set of one node.
    """
    if root not in dofs.SUPPORTS:
        raise ValueError(f"root must be one of {dofs.SUPPORTS}, got {root!r}")
    items = list(({} if supports is None else dict(supports)).items())
    out = {}
    for key, kind in sorted(items, key=lambda kv: not isinstance(kv[0], str)):  # sets first
        if not isinstance(kind, Prescribed) and kind not in dofs.SUPPORTS:
            raise ValueError(f"support at node {key!r} must be one of {dofs.SUPPORTS} "
                             f"or an ancf_model.Prescribed, got {kind!r}")
        nodes = _support_nodes(key, mesh)
        if isinstance(kind, Prescribed):
            if len(nodes) != 1:
                raise ValueError(f"a Prescribed support needs one node, node set {key!r} "
                                 f"has {len(nodes)}")
            kind.evaluate(0.0, dim)
        out.update({node: kind for node in nodes})
    out.setdefault(int(mesh.node_sets["root"][0]), root)
    return out


def _support_nodes(key, mesh) -> list:
    """Non-negative node indices that a ``supports`` key names (ValueError if none)."""
    n_nodes = mesh.n_nodes
    if isinstance(key, str):
        if key not in mesh.node_sets:
            raise ValueError(f"support node set must be one of {sorted(mesh.node_sets)}, "
                             f"got {key!r}")
        return [int(n) for n in mesh.node_sets[key]]
    if isinstance(key, bool) or not isinstance(key, (int, np.integer)) \
            or not -n_nodes <= key < n_nodes:
        raise ValueError(f"support node index must be an integer in [{-n_nodes}, "
                         f"{n_nodes - 1}] or a node set name {sorted(mesh.node_sets)}, "
                         f"got {key!r}")
    return [int(key) % n_nodes]


def kinds(supports: dict) -> dict:
    """``node -> "free" | "pinned" | "clamped"`` for :func:`ancf_model.dofs.reduction`
    (a prescribed node is pinned: its position coordinates are not unknowns)."""
    return {n: "pinned" if isinstance(k, Prescribed) else k for n, k in supports.items()}


def prescribed_dofs(supports: dict, dim: int) -> tuple:
    """``((node, Prescribed), ...)`` sorted by node, and their position DOFs (k dim,)."""
    items = tuple(sorted((n, k) for n, k in supports.items() if isinstance(k, Prescribed)))
    idx = np.concatenate([dofs.position_dofs(n, dim) for n, _ in items]) if items \
        else np.zeros(0, dtype=int)
    return items, idx


def motion(model, t: float) -> tuple:
    """Prescribed ``q_p, v_p, a_p`` at ``t`` on :attr:`Model.prescribed_dofs`.

    Each is (k dim,) for k prescribed nodes; ValueError as
    :meth:`Prescribed.evaluate`.
    """
    if not model.prescribed:
        empty = np.zeros(0)
        return empty, empty, empty
    parts = [p.evaluate(t, model.dim) for _, p in model.prescribed]
    return tuple(np.concatenate([part[i] for part in parts]) for i in range(3))


def fixed_part(model, t: float) -> np.ndarray:
    """``q_p(t)`` (n_dof,): the constrained coordinates at ``t``, 0 elsewhere."""
    out = model.q_fixed.copy()
    out[model.prescribed_dofs] = motion(model, t)[0]
    return out


def averages(model, state, drive, qm0, vm0, alpha_m: float, alpha_f: float) -> np.ndarray:
    """The generalized-alpha predictor of a step with prescribed motion.

    The prescribed coordinates are not unknowns: their values at
    ``t_{n+1}`` are ``drive = (q_p, v_p, a_p)`` (:func:`motion`), so their
    alpha-averages ``(1 - alpha) x_{n+1} + alpha x_n`` are final.  They are
    put into the averaged predicted coordinates ``qm0`` and velocities
    ``vm0`` (None without damping) in place; returns the predictor's
    accelerations (n_dof,): ``a_n`` on the free coordinates (whose Newton
    corrections add to it) and the averaged ``a_p`` on the prescribed ones.
    """
    p = model.prescribed_dofs
    qm0[p] = (1 - alpha_f) * drive[0] + alpha_f * state.q[p]
    if vm0 is not None:
        vm0[p] = (1 - alpha_f) * drive[1] + alpha_f * state.v[p]
    am0 = state.a.copy()
    am0[p] = (1 - alpha_m) * drive[2] + alpha_m * state.a[p]
    return am0


def is_time(t) -> float:
    """``t`` as a finite float [s] (ValueError otherwise)."""
    if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, float, np.integer,
                                                            np.floating)) \
            or not math.isfinite(float(t)):
        raise ValueError(f"t must be a finite time [s], got {shown(t)}")
    return float(t)
