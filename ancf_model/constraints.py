"""Supports and prescribed motion: ``q = q_p(t) + T z``.

The support kinds ``"free"``, ``"pinned"`` and ``"clamped"`` are described
in :mod:`ancf_model.dofs`.  Two more forms:

* :class:`Fixed` holds single components of a node's position and slope
  at their reference values, e.g. ``Fixed(position="y")`` (a roller on a
  surface normal to y: the node slides along x, z, its slope is free);
* :class:`Prescribed` drives a node's *position* along a given path
  ``r(t)`` and leaves its slope free (a driven pin), or, with ``slope=g``,
  also its slope (a driven clamp, below).  The driven coordinates are
  removed from the unknowns like those of a pinned node, and ``q_p(t)``
  holds their values.

Driven clamp.  ``Prescribed(position=f, slope=g)`` prescribes the *whole*
slope vector ``r'(t) = |r'_0| g(t) / |g(t)|`` (``r'_0`` the node's
reference slope): the support map ``T`` is constant in the solvers, and a
clamp that turns while its slope length stays free would need a
time-dependent ``T`` (the column ``g(t) / |g(t)|``).  Limit: the slope
length -- the axial stretch at the node -- is held at its reference value,
so the axial strain at a driven clamp's node stays the reference one
(``eps = |r'_0| - 1``, 0 for a straight beam) whatever the axial force, as
at a fully clamped ANCF node (see ``"clamped"`` in :mod:`ancf_model.dofs`);
the beam next to it is somewhat stiffer axially (within one element).  The
reaction on the slope coordinates then has a component along ``r'`` (the
axial force the stretch constraint carries) besides the clamp's moment.

The solvers use the prescribed velocity and acceleration as well:

* generalized-alpha (:class:`ancf_model.GeneralizedAlpha`) sets ``q``,
  ``v`` and ``a`` of the prescribed coordinates (positions and, for a
  driven clamp, slopes) to their values at every time level; their inertia
  ``M_fp a_p`` and, with damping, their strain rate enter the balance of
  the free coordinates, which are integrated as before (the iteration
  matrix is unchanged, only free coordinates are unknowns);
* :func:`ancf_model.solve_static` uses ``r(t)`` (and ``r'(t)``) at its
  ``t`` (default 0);
* the support reaction (``GeneralizedAlpha.reaction()``) is the force the
  drive exerts on the beam, inertia of the driven node included, and with
  ``moments=True`` a driven clamp's moment; its work (forces on positions,
  moments on slopes) is part of the integrator's ``work`` (the energy
  balance).

Omitted derivatives.  ``velocity`` and ``acceleration`` (``slope_rate``
and ``slope_acceleration``) default to a derivative of the next lower
function that *is* given, by central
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


#: names of the functions of a Prescribed: (value, first, second derivative)
_POSITION = ("position", "velocity", "acceleration")
_SLOPE = ("slope", "slope_rate", "slope_acceleration")
#: component names of Fixed, by axis
AXES = "xyz"


@dataclass(frozen=True)
class Prescribed:
    """A support that moves a node along a path ``r(t)`` [m], optionally turning its slope.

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
    slope : callable, optional
        ``slope(t)`` -> the slope direction g (dim,) [1], any non-zero length
        (normalised here): a driven clamp.  The node's whole slope vector
        is prescribed, ``r' = |r'_0| g / |g|``, so its stretch stays the
        reference one (the limit explained in :mod:`ancf_model.constraints`).
        Default None: the slope is free (a driven pin).
    slope_rate : callable, optional
        ``slope_rate(t)`` -> dg/dt (dim,) [1/s], the derivative of the
        function ``slope`` (not of its unit vector); default: central
        differences of ``slope``.  Only with ``slope``.
    slope_acceleration : callable, optional
        ``slope_acceleration(t)`` -> d2g/dt2 (dim,) [1/s^2]; default: central
        differences of ``slope_rate`` (given or differenced).  Only with
        ``slope``.
    """

    position: Callable
    velocity: Optional[Callable] = None
    acceleration: Optional[Callable] = None
    slope: Optional[Callable] = None
    slope_rate: Optional[Callable] = None
    slope_acceleration: Optional[Callable] = None

    def __post_init__(self):
        for name in _POSITION + _SLOPE:
            fn = getattr(self, name)
            if not (callable(fn) or (fn is None and name != "position")):
                raise ValueError(f"Prescribed: {name} must be a callable of t, got {shown(fn)}")
        for name in _SLOPE[1:]:
            if self.slope is None and getattr(self, name) is not None:
                raise ValueError(f"Prescribed: {name} needs slope (the slope direction "
                                 "function of a driven clamp), got slope=None")

    def __repr__(self) -> str:
        given = [n for n in _POSITION[1:] + _SLOPE if getattr(self, n) is not None]
        return "Prescribed(position" + "".join(f", {n}" for n in given) + ")"

    def evaluate(self, t: float, dim: int) -> tuple:
        """Position [m], velocity [m/s] and acceleration [m/s^2] at ``t``, each (dim,).

        ValueError (naming the function, ``t`` and the value) when a function
        returns something that is not ``dim`` finite numbers.
        """
        return _triple(self, _POSITION, t, dim)

    def evaluate_slope(self, t: float, dim: int, length: float = 1.0) -> tuple:
        """Slope ``r' = length g / |g|`` [1] and its first two time derivatives.

        Each (dim,) [1, 1/s, 1/s^2]; the derivatives of the unit vector
        ``u = g / n`` (``n = |g|``) follow from those of ``g``:
        ``u' = (g' - n' u) / n``, ``u'' = (g'' - 2 n' u' - n'' u) / n`` with
        ``n' = u . g'``, ``n'' = u' . g' + u . g''``.  ValueError as
        :meth:`evaluate`, and for a zero ``g`` (no direction) or a
        Prescribed without ``slope``.
        """
        if self.slope is None:
            raise ValueError("Prescribed: evaluate_slope needs slope, got slope=None")
        g, dg, ddg = _triple(self, _SLOPE, t, dim)
        n = math.sqrt(float(g @ g))
        if n == 0.0:
            raise ValueError(f"prescribed slope({t!r}) must be a non-zero direction, "
                             f"got {shown(g.tolist())}")
        u = g / n
        n1 = float(u @ dg)
        u1 = (dg - n1 * u) / n
        u2 = (ddg - 2.0 * n1 * u1 - (float(u1 @ dg) + float(u @ ddg)) * u) / n
        return length * u, length * u1, length * u2


def _triple(drive, names, t, dim) -> tuple:
    """Value and two derivatives of ``drive``'s functions ``names`` at ``t``."""
    f, df, ddf = (getattr(drive, n) for n in names)
    x = _value(f, names[0], t, dim)
    v = _derivative(f, names[0], t, dim) if df is None else _value(df, names[1], t, dim)
    if ddf is not None:
        a = _value(ddf, names[2], t, dim)
    elif df is not None:
        a = _derivative(df, names[1], t, dim)
    else:
        a = _second_derivative(f, names[0], t, dim)
    return x, v, a


@dataclass(frozen=True)
class Fixed:
    """A support that holds chosen components of a node's position and slope.

    The components are held at their reference values; the others stay
    free.  E.g. ``Fixed(position="y")`` is a roller on a surface normal to
    y (the node slides along x and z, its slope turns and stretches);
    ``Fixed(position="xy", slope="y")`` in 2D on a beam along x is the
    clamp with free stretch (``"clamped"``) written per component.

    Parameters
    ----------
    position : str
        Axes of ``r`` held, a string of distinct letters from ``"xyz"``
        (global axes; ``"z"`` in 3D only); default none.
    slope : str
        Axes of ``r'`` held, the same way; default none.  At least one
        component must be held.
    """

    position: str = ""
    slope: str = ""

    def __post_init__(self):
        for name in ("position", "slope"):
            value = getattr(self, name)
            if not isinstance(value, str) or any(c not in AXES for c in value) \
                    or len(set(value)) != len(value):
                raise ValueError(f"Fixed: {name} must be a string of distinct axes from "
                                 f"{AXES!r} (e.g. 'y' or 'xy'), got {shown(value)}")
        if not self.position and not self.slope:
            raise ValueError("Fixed: give the held components, e.g. position='y' or "
                             "slope='y'; got neither (use \"free\" for no support)")

    def __repr__(self) -> str:
        given = [f"{n}={getattr(self, n)!r}" for n in ("position", "slope") if getattr(self, n)]
        return "Fixed(" + ", ".join(given) + ")"

    def components(self, dim: int) -> tuple:
        """Held ``(position, slope)`` component indices (ValueError for an axis >= dim)."""
        axes = AXES[:dim]
        for name in ("position", "slope"):
            if any(c not in axes for c in getattr(self, name)):
                raise ValueError(f"Fixed: {name} axes must be from {axes!r} in {dim}D, "
                                 f"got {getattr(self, name)!r}")
        return tuple(tuple(sorted(axes.index(c) for c in getattr(self, name)))
                     for name in ("position", "slope"))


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


def _second_derivative(fn, name, t, dim) -> np.ndarray:
    lo, hi, span = _step(t)
    mid = _value(fn, name, t, dim)
    return (_value(fn, name, hi, dim) - 2.0 * mid
            + _value(fn, name, lo, dim)) / (0.25 * span * span)


def parse_supports(root: str, supports, mesh, dim: int) -> dict:
    """``node -> kind | Fixed | Prescribed`` with non-negative nodes.

    Keys are node indices (negative ones count from the end of the node
    list) or names of the mesh's node sets (``"root"``, ``"tip"``): a kind
    given for a set applies to each of its nodes, and an entry for a node
    index overrides it.  ``root`` applies to the root node unless
    ``supports`` names it.  A :class:`Fixed` support is checked against
    ``dim``; a :class:`Prescribed` one at ``t = 0`` (ValueError if its
    functions do not give ``dim`` finite numbers there), and on a node set
    it needs a set of one node.
    """
    if root not in dofs.SUPPORTS:
        raise ValueError(f"root must be one of {dofs.SUPPORTS}, got {root!r}")
    items = list(({} if supports is None else dict(supports)).items())
    out = {}
    for key, kind in sorted(items, key=lambda kv: not isinstance(kv[0], str)):  # sets first
        if not isinstance(kind, (Prescribed, Fixed)) and kind not in dofs.SUPPORTS:
            raise ValueError(f"support at node {key!r} must be one of {dofs.SUPPORTS}, "
                             f"an ancf_model.Fixed or an ancf_model.Prescribed, got {kind!r}")
        nodes = _support_nodes(key, mesh)
        if isinstance(kind, Fixed):
            kind.components(dim)
        if isinstance(kind, Prescribed):
            if len(nodes) != 1:
                raise ValueError(f"a Prescribed support needs one node, node set {key!r} "
                                 f"has {len(nodes)}")
            kind.evaluate(0.0, dim)
            if kind.slope is not None:
                kind.evaluate_slope(0.0, dim)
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


def kinds(supports: dict, dim: int) -> dict:
    """``node -> kind`` for :func:`ancf_model.dofs.reduction`: the strings
    ``"free" | "pinned" | "clamped"`` as they are, :class:`Fixed` and
    :class:`Prescribed` as their held ``(position, slope)`` components
    (a driven pin holds the position, a driven clamp position and slope)."""
    every = tuple(range(dim))
    out = {}
    for node, kind in supports.items():
        if isinstance(kind, Fixed):
            out[node] = kind.components(dim)
        elif isinstance(kind, Prescribed):
            out[node] = (every, every if kind.slope is not None else ())
        else:
            out[node] = kind
    return out


def prescribed_dofs(supports: dict, dim: int) -> tuple:
    """``((node, Prescribed), ...)`` sorted by node, and their driven DOFs.

    The DOFs node by node: the position's, then (driven clamp) the slope's.
    """
    items = tuple(sorted(((n, k) for n, k in supports.items() if isinstance(k, Prescribed)),
                         key=lambda nk: nk[0]))
    parts = []
    for n, k in items:
        parts.append(dofs.position_dofs(n, dim))
        if k.slope is not None:
            parts.append(dofs.slope_dofs(n, dim))
    idx = np.concatenate(parts) if parts else np.zeros(0, dtype=int)
    return items, idx


def motion(model, t: float) -> tuple:
    """Prescribed ``q_p, v_p, a_p`` at ``t`` on :attr:`Model.prescribed_dofs`.

    Each is (k,) in the order of those DOFs; a driven clamp's slope has the
    length of the node's reference slope.  ValueError as
    :meth:`Prescribed.evaluate`.
    """
    if not model.prescribed:
        empty = np.zeros(0)
        return empty, empty, empty
    parts, d = [], model.dim
    for node, drive in model.prescribed:
        parts.append(drive.evaluate(t, d))
        if drive.slope is not None:
            ref = model.q0[dofs.slope_dofs(node, d)]
            parts.append(drive.evaluate_slope(t, d, math.sqrt(float(ref @ ref))))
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
