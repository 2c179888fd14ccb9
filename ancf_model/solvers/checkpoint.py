"""Complete integrator state as plain data (no pickle), and its validation.

The dictionary holds only numbers, strings and 1-D float arrays, so it can
be written as JSON or raw floats; restoring it never executes anything.
Restoring recomputes the factorization of the iteration matrix from the
saved point ``(factor_q, factor_h)``, so a restored integrator continues
bit-identically.
"""
import math

import numpy as np

from ..state import State

FORMAT = "ancf_model.GeneralizedAlpha/1"
_SCALARS = ("t", "work", "factor_h", "h_max", "rho_inf")
_COUNTERS = ("n_steps", "n_newton", "n_factorizations", "n_rejected")


def get_state(integ) -> dict:
    """Snapshot of a :class:`GeneralizedAlpha` as a dict of plain data."""
    s = integ.state
    _, forces, torques = integ._loads_now
    return {"format": FORMAT, "element": integ.model.element.name,
            "n_dof": integ.model.n_dof, "t": s.t, "q": s.q.copy(), "v": s.v.copy(),
            "a": s.a.copy(), "work": integ.work, "forces": np.ravel(forces).copy(),
            "torques": np.ravel(torques).copy(),
            "factor_q": np.zeros(0) if integ._factor_q is None else integ._factor_q.copy(),
            "factor_h": integ._factor_h, "h_max": integ.h_max, "rho_inf": integ.rho_inf,
            **{k: getattr(integ, k) for k in _COUNTERS}}


def _array(d, key, size):
    try:
        x = np.array(d[key], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"state field {key!r} must be a numeric array") from None
    if x.shape != (size,) or not np.all(np.isfinite(x)):
        raise ValueError(f"state field {key!r} must be {size} finite numbers, got shape {x.shape}")
    return x


def _scalar(d, key):
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(v):
        raise ValueError(f"state field {key!r} must be a finite number, got {v!r}")
    return float(v)


def parse_state(model, d) -> dict:
    """Validate a state dict for ``model``; returns clean values or raises ValueError."""
    if not isinstance(d, dict):
        raise ValueError(f"state must be a dict, got {type(d).__name__}")
    if d.get("format") != FORMAT:
        raise ValueError(f"state format must be {FORMAT!r}, got {d.get('format')!r}")
    missing = [k for k in ("q", "v", "a", "forces", "torques", "factor_q", *_SCALARS, *_COUNTERS)
               if k not in d]
    if missing:
        raise ValueError(f"state is missing fields {missing}")
    if d.get("element") != model.element.name or d.get("n_dof") != model.n_dof:
        raise ValueError(f"state is for {d.get('element')!r} with {d.get('n_dof')!r} DOFs, "
                         f"not {model.element.name!r} with {model.n_dof} DOFs")
    n, nn = model.n_dof, model.n_nodes
    out = {k: _array(d, k, n) for k in ("q", "v", "a")}
    out["forces"] = _array(d, "forces", nn * model.dim).reshape(nn, model.dim)
    width = 1 if model.dim == 2 else 3
    out["torques"] = _array(d, "torques", nn * width).reshape((nn,) if width == 1 else (nn, 3))
    fq = np.asarray(d["factor_q"], dtype=float).ravel()
    out["factor_q"] = None if fq.size == 0 else _array(d, "factor_q", n)
    out.update({k: _scalar(d, k) for k in _SCALARS})
    if out["h_max"] <= 0 or not 0 <= out["rho_inf"] <= 1 or out["factor_h"] < 0:
        raise ValueError("state fields h_max > 0, 0 <= rho_inf <= 1, factor_h >= 0 required")
    if out["factor_q"] is not None and out["factor_h"] <= 0:
        raise ValueError("state field factor_h must be > 0 when factor_q is given")
    for k in _COUNTERS:
        v = d[k]
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"state field {k!r} must be a non-negative integer, got {v!r}")
        out[k] = int(v)
    return out


def restore(integ, data) -> None:
    """Restore ``integ`` from :func:`get_state` data; nothing changes if refused."""
    d = parse_state(integ.model, data)
    factor = None
    if d["factor_q"] is not None:
        saved = (integ._factor, integ._factor_q, integ._factor_h, integ.n_factorizations,
                 integ.rho_inf)
        integ.rho_inf = d["rho_inf"]  # the factor depends on it
        try:
            integ._factorize(d["factor_q"], d["factor_h"])
            factor = integ._factor
        except np.linalg.LinAlgError as err:
            raise ValueError(f"state field factor_q gives a singular matrix ({err})") from None
        finally:
            (integ._factor, integ._factor_q, integ._factor_h, integ.n_factorizations,
             integ.rho_inf) = saved
    integ._factor, integ._factor_q, integ._factor_h = factor, d["factor_q"], d["factor_h"]
    integ.h_max, integ.rho_inf, integ.work = d["h_max"], d["rho_inf"], d["work"]
    integ.loading.set_forces(d["forces"])
    integ.loading.torques = d["torques"]
    integ.state = State(d["t"], d["q"], d["v"], d["a"])
    integ._loads_now = (d["t"], d["forces"], d["torques"])
    for k in _COUNTERS:
        setattr(integ, k, d[k])
    integ.status, integ.message = "running", None
