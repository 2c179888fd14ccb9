"""The format of an integrator state (no pickle), its validation and (de)serialization.

The stepper exports and imports its complete state as plain data
(``GeneralizedAlpha.export_state`` / ``import_state``); this module only adds
the format's header (``format``, ``element``, ``n_dof``), flattens the arrays
(an absent ``factor_q`` is empty) and checks a state before it is imported.
The dictionary holds only numbers, strings and 1-D float arrays, so it can
be written as JSON or raw floats; restoring it never executes anything.
Restoring recomputes the factorization of the iteration matrix from the
saved point ``(factor_q, factor_h)``, so a restored integrator continues
bit-identically.

Loads: ``forces`` and ``torques`` are the nodal loads held at the state's
time ``t``, ``pressure`` (one number) and ``edge_loads`` (a plate's
``n_edges x dim``, none for a beam) the surface loads held then.  Restoring sets them as the integrator's constant loads; time
functions ``forces(t)``/``torques(t)`` given to the integrator are
configuration, not data (a state cannot carry a callable), and both stay:
they define the loads after ``t``, so a rollback of an integrator with
time functions repeats its steps bit for bit, and an integrator without
them holds the saved values.
"""
import math

import numpy as np

from .. import plate_loads
from ..validation import count, shown
from . import timegrid

#: 2: the held surface loads ``pressure`` and ``edge_loads`` (plates)
FORMAT = "ancf_model.GeneralizedAlpha/2"
_VECTORS = ("q", "v", "a")
#: the stepper's counters
COUNTERS = ("n_steps", "n_newton", "n_factorizations", "n_rejected")
#: every field of a state, exactly what :func:`get_state` writes
FIELDS = frozenset(("format", "element", "n_dof", *_VECTORS, "work", "forces", "torques",
                    "pressure", "edge_loads", "factor_q", "t", "factor_h", "h_max", "rho_inf", *COUNTERS))
#: largest counter accepted: a signed 64-bit integer (2**63 steps would take aeons)
_MAX_COUNT = 2**63 - 1
#: largest factor_h relative to h_max: steps are at most h_max (1 + 1e-9) long
#: (timegrid.COUNT_RTOL) plus the round-off of t_new - t, < 7e-16 |t| <= 7e-4 h since no
#: step is shorter than 1e-12 |t| (timegrid.MIN_STEP_RATIO)
_FACTOR_H_RTOL = 1e-3


def get_state(integ) -> dict:
    """Snapshot of a :class:`GeneralizedAlpha` as a dict of plain data.

    ``factor_q`` is empty and ``factor_h`` 0 while no factorization is held (also when
    the next step is due to refactor), so that a restored stepper refactors just as
    the original does.
    """
    out = {"format": FORMAT, "element": integ.model.element.name, "n_dof": integ.model.n_dof}
    for key, value in integ.export_state().items():
        if value is None:
            value = np.zeros(0)
        out[key] = np.ravel(value) if isinstance(value, np.ndarray) else value
    return out


def _array(d, key, size):
    try:
        x = np.array(d[key], dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"state field {key!r} must be a numeric array") from None
    if x.shape != (size,) or not np.isfinite(x).all():  # the method: no wrapper
        raise ValueError(f"state field {key!r} must be {size} finite numbers, got shape {x.shape}")
    return x


def _scalar(d, key, low=-math.inf, high=math.inf, allowed="a finite number"):
    """``d[key]`` as a float in [low, high] (ValueError naming the field and the range)."""
    v = d[key]
    try:
        x = float(v) if isinstance(v, (int, float, np.integer, np.floating)) \
            and not isinstance(v, (bool, np.bool_)) else math.nan
    except OverflowError:  # an integer beyond the float range
        x = math.nan
    if not (math.isfinite(x) and low <= x <= high):
        raise ValueError(f"state field {key!r} must be {allowed}, got {shown(v)}")
    return x


def _count(d, key):
    return count(f"state field {key!r}", d[key], 0, _MAX_COUNT, "2**63 - 1")


def _check_fields(model, d):
    if not isinstance(d, dict):
        raise ValueError(f"state must be a dict, got {type(d).__name__}")
    if d.get("format") != FORMAT:
        raise ValueError(f"state format must be {FORMAT!r}, got {shown(d.get('format'))}")
    missing, unknown = sorted(FIELDS - set(d)), sorted(map(str, set(d) - FIELDS))
    if missing or unknown:
        what = [f"is missing fields {shown(missing)}"] if missing else []
        what += [f"has unknown fields {shown(unknown)}"] if unknown else []
        raise ValueError(f"state {' and '.join(what)}; the fields are {sorted(FIELDS)}")
    if d["element"] != model.element.name or type(d["n_dof"]) is not int \
            or d["n_dof"] != model.n_dof:
        raise ValueError(f"state is for {shown(d['element'])} with {shown(d['n_dof'])} "
                         f"DOFs, not {model.element.name!r} with {model.n_dof} DOFs")


def parse_state(model, d) -> dict:
    """Validate a state dict for ``model``; returns clean values or raises ValueError.

    Every field of :func:`get_state` must be there, and nothing else; each refusal names
    the field and its allowed range.
    """
    _check_fields(model, d)
    n, nn = model.n_dof, model.n_nodes
    out = {k: _array(d, k, n) for k in _VECTORS}
    out["forces"] = _array(d, "forces", nn * model.dim).reshape(nn, model.dim)
    width = 1 if model.dim == 2 else 3
    out["torques"] = _array(d, "torques", nn * width).reshape((nn,) if width == 1 else (nn, 3))
    n_edges = len(plate_loads.edges(model))
    out["pressure"] = _array(d, "pressure", 1).reshape(())
    if not n_edges and out["pressure"] != 0.0:
        raise ValueError(f"state field 'pressure' must be 0 for a {model.element.name} "
                         "model (no surface)")
    out["edge_loads"] = _array(d, "edge_loads", n_edges * model.dim).reshape(n_edges,
                                                                               model.dim)
    try:
        empty = np.size(d["factor_q"]) == 0
    except (TypeError, ValueError):
        empty = False
    out["factor_q"] = None if empty else _array(d, "factor_q", n)
    out["t"], out["work"] = _scalar(d, "t"), _scalar(d, "work")
    h_max = out["h_max"] = _scalar(d, "h_max", 5e-324, allowed="a finite number > 0 [s]")
    out["rho_inf"] = _scalar(d, "rho_inf", 0.0, 1.0, "a number in [0, 1]")
    if out["factor_q"] is None:
        out["factor_h"] = _scalar(d, "factor_h", 0.0, 0.0, "0 when factor_q is empty")
    else:
        low, high = timegrid.MIN_STEP_RATIO * h_max, (1.0 + _FACTOR_H_RTOL) * h_max
        out["factor_h"] = _scalar(d, "factor_h", low, high,
                                  f"in [{low:.6g}, {high:.6g}] s (1e-12 to 1 + 1e-3 times "
                                  "h_max) when factor_q is given")
    out.update({k: _count(d, k) for k in COUNTERS})
    return out


def restore(integ, data) -> None:
    """Restore ``integ`` from :func:`get_state` data; nothing changes if refused."""
    integ.import_state(parse_state(integ.model, data))
