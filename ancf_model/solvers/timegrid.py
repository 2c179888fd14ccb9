"""The internal time grid of :meth:`GeneralizedAlpha.step_to`.

A request to integrate over ``span = t - t0`` is split into ``n`` equal internal steps
no longer than ``h_max``.  Two rules keep that grid sound:

* **The count does not depend on round-off in t.**  A master that sums ``t += dt``
  carries an error of a few ulp(t) in ``t``: with dt = 1e-4 s that is ~1e-12 of dt
  already at t ~ 1 s, and ``ceil(span / h_max)`` of a ratio of 1 + 2e-12 gives two half
  steps (and a refactorization of the iteration matrix at every change of the step).
  A ratio within :data:`COUNT_RTOL` of a whole number is that number of steps.
* **No step is too short to mean anything.**  Steps shorter than :data:`MIN_STEP_RATIO`
  of ``max(h_max, |t|)`` are refused (see :func:`shortest_step`).
"""
import math

#: a ratio r = span / h_max within this times max(1, r) of a whole number is that number
#: of steps: the steps it allows are at most 1e-9 longer than h_max, far below anything
#: that changes accuracy or stability.
COUNT_RTOL = 1e-9

#: plus this many ulp of the larger |time|, divided by h_max: the round-off of the span
#: itself, which exceeds 1e-9 of dt = 1e-4 s from |t| ~ 450 s on.  A master's t_{k+1} =
#: t_k + dt, its offset from the FMU's own time and the FMU's t + dt add up to ~2.5 ulp.
COUNT_ULPS = 4.0

#: shortest internal step relative to max(h_max, |t|).  Against |t|: the step length
#: t_new - t is then resolved to ~1e-3 or better (round-off ~3 ulp(t) < 7e-16 |t|);
#: against h_max: the step changes q by 1e-12 (velocity part) and 1e-24 (acceleration
#: part) of a full step's change, below round-off, while its iteration matrix carries
#: M / (beta h^2), 1e24 times a full step's, so nothing meaningful is computed.
MIN_STEP_RATIO = 1e-12


def internal_steps(t0: float, t: float, h_max: float):
    """Number of equal internal steps from ``t0`` to ``t``.

    Parameters
    ----------
    t0, t : float
        Start and end of the interval [s], ``t > t0``.
    h_max : float
        Largest internal step [s], > 0.

    Returns
    -------
    int or float
        ``round(r)`` for ``r = (t - t0) / h_max`` within ``COUNT_RTOL * max(1, r)`` plus
        ``COUNT_ULPS`` ulp(max(|t0|, |t|)) / h_max of it, else ``ceil(r)``; at least 1.
        ``math.inf`` if ``r`` overflows.
    """
    r = (t - t0) / h_max
    if not math.isfinite(r):
        return math.inf
    n = round(r)
    slack = COUNT_RTOL * max(1.0, r) + COUNT_ULPS * math.ulp(max(abs(t0), abs(t))) / h_max
    if not abs(r - n) <= slack:
        n = math.ceil(r)
    return max(1, n)


def shortest_step(h_max: float, *times: float) -> float:
    """Shortest meaningful internal step [s]: ``MIN_STEP_RATIO * max(h_max, |t|...)``.

    Parameters
    ----------
    h_max : float
        Largest internal step [s].
    *times : float
        The times the step lies between [s].
    """
    return MIN_STEP_RATIO * max(h_max, *(abs(t) for t in times))


def target(t, t_now: float) -> float:
    """``t`` as a float; ValueError unless it is finite and >= ``t_now`` [s]."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a number [s], got {t!r}") from None
    if not math.isfinite(t) or t < t_now:
        raise ValueError(f"t must be finite and >= the current time {t_now!r} s, got {t!r}")
    return t


def plan(t0: float, t: float, h_max: float, max_steps=None) -> tuple:
    """The internal grid of a request from ``t0`` to ``t > t0``, or why it is refused.

    Parameters
    ----------
    t0, t : float
        Start and end [s].
    h_max : float
        Largest internal step [s].
    max_steps : int, optional
        Most internal steps allowed (None: no limit).

    Returns
    -------
    n : int or float
        Number of internal steps (:func:`internal_steps`).
    h_min : float
        Shortest allowed (halved) step [s] (:func:`shortest_step`).
    problem : str or None
        Why the request is refused, None if it is not.
    """
    n = internal_steps(t0, t, h_max)
    h, h_min = (t - t0) / n, shortest_step(h_max, t0, t)
    problem = None
    if max_steps is not None and n > max_steps:
        problem = (f"the step from t = {t0!r} s to {t!r} s needs {n} internal steps of at "
                   f"most h_max = {h_max!r} s, more than max_steps = {max_steps}")
    elif not h >= h_min:
        problem = (f"the internal step {h:.3g} s from t = {t0!r} s to {t!r} s is shorter "
                   f"than the shortest meaningful step {h_min:.3g} s ({MIN_STEP_RATIO:g} "
                   "of max(h_max, |t|))")
    return n, h_min, problem
