"""Designs of a parameter study: full grids and Latin-hypercube samples.

A :class:`Design` is the list of runs: ``names`` (FMU variables) and
``values`` (n_runs, n_names), in the order the runs are reported.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Design", "grid", "latin_hypercube"]


@dataclass(frozen=True)
class Design:
    """The runs of a study.

    Attributes
    ----------
    names : tuple of str
        The varied FMU variables (parameters or inputs).
    values : ndarray, shape (n_runs, n_names)
        One row per run, in the order of the result table.
    kind : str
        ``"grid"`` or ``"sample"`` (how the rows were made; the plot uses it).
    """

    names: tuple
    values: np.ndarray
    kind: str = "grid"

    def __len__(self) -> int:
        return self.values.shape[0]


def _finite_values(name: str, values) -> np.ndarray:
    """``values`` as a 1-D float array of at least one finite number."""
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"grid values of {name!r} must be one or more finite numbers, "
                         f"got {values!r}")
    return arr


def grid(parameters: dict) -> Design:
    """The full factorial grid of ``parameters`` (name -> values).

    Parameters
    ----------
    parameters : dict
        FMU variable name -> sequence of values (in the variable's SI unit).
        The order of the dict sets the order of the columns.

    Returns
    -------
    Design
        Rows in ``itertools.product`` order: the last name varies fastest.

    Raises
    ------
    ValueError
        No parameter, or a parameter without finite values.
    """
    if not parameters:
        raise ValueError("parameters must name at least one variable to vary, got none")
    names = tuple(parameters)
    axes = [_finite_values(n, parameters[n]) for n in names]
    rows = np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(names))
    return Design(names, rows, "grid")


def latin_hypercube(ranges: dict, n_samples: int, seed: int = 0) -> Design:
    """``n_samples`` runs spread over ``ranges`` by Latin-hypercube sampling.

    Parameters
    ----------
    ranges : dict
        FMU variable name -> ``(low, high)`` in the variable's SI unit
        (``low < high``, both finite).
    n_samples : int
        Number of runs (>= 1).
    seed : int
        Seed of the sampler (:class:`scipy.stats.qmc.LatinHypercube`; default 0): the
        same seed gives the same runs.

    Returns
    -------
    Design
        Each variable's range cut into ``n_samples`` equal strata, one sample
        in each.

    Raises
    ------
    ValueError
        No range, a range that is not ``low < high``, or ``n_samples < 1``.
    """
    from scipy.stats import qmc
    if not ranges:
        raise ValueError("ranges must name at least one variable to vary, got none")
    if int(n_samples) != n_samples or n_samples < 1:
        raise ValueError(f"n_samples must be an integer >= 1, got {n_samples!r}")
    names = tuple(ranges)
    low, high = np.array([[float(v) for v in ranges[n]] for n in names]).T
    bad = [n for n, a, b in zip(names, low, high)
           if not (math.isfinite(a) and math.isfinite(b) and a < b)]
    if bad:
        raise ValueError(f"ranges must be (low, high) with finite low < high; not so for "
                         f"{', '.join(bad)}")
    try:
        sampler = qmc.LatinHypercube(d=len(names), rng=np.random.default_rng(seed))
    except TypeError:  # scipy < 1.15 calls it seed
        sampler = qmc.LatinHypercube(d=len(names), seed=np.random.default_rng(seed))
    unit = sampler.random(int(n_samples))
    return Design(names, qmc.scale(unit, low, high), "sample")
