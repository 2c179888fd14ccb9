"""Flexible-pendulum benchmark: ``ancf_model`` against Exudyn.

The flexible pendulum of Berzeri & Shabana (2000): L = 1.2 m,
A = 0.0018 m^2, I = 1.215e-8 m^4, rho = 5540 kg/m^3, E = 0.7e6 Pa,
g = 9.81 m/s^2 in -y, pinned at the origin, released at rest along +x,
simulated for 1 s with elastic-line strains and trapezoidal-like
generalized-alpha (``rho_inf = 1``) in both codes.

Printed:

1. for each number of elements n (default 8, 16, 32, 64, 128) at
   h = 1e-4: the median wall time of the time loop of our library
   (``sim.stats["wall_time"]``) and of ``exu.SolveDynamic``, us per step,
   us per Newton iteration, the ratio ours/Exudyn and the tip difference
   between the two codes at t = 1 (same mesh, so it should be small);
2. a log-log fit of us/step against n for both codes (slope <= 1 means the
   cost per step grows no faster than linearly);
3. at matched accuracy (n = 16, and 32 unless ``--quick``): for each code
   the largest step from a ladder of h = 0.01/k whose tip trajectory
   (sampled every 0.01 s) stays within 1e-3 m of that code's own
   converged solution (h_ref = 2.5e-5), and the ratio of the wall times
   at those steps.

All times are medians of ``--repeats`` (>= 3) runs; runs of the two codes
alternate and never run in parallel.

With ``--baseline DIR`` (a checkout of an earlier commit, e.g. made by
``git worktree add /tmp/before HEAD~1``) the equal-step runs of our library
are repeated, alternating, with the library of ``DIR`` (in a subprocess,
the same model and the same timing of the time loop) and both us/step are
printed with their ratio: the refactoring check of issue 6.

Usage::

    python benchmarks/pendulum.py [--repeats 3] [--elements 8 16 32]
                                  [--quick] [--baseline DIR]
"""

import argparse
import contextlib
import io
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import ancf_model as am
from exudyn_pendulum import (  # the sibling script (its folder is sys.path[0])
    AREA,
    DENSITY,
    GRAVITY,
    LENGTH,
    SECOND_MOMENT,
    YOUNGS_MODULUS,
    run_exudyn_pendulum,
)

H_EQUAL = 1e-4
T_END = 1.0
TIP_TOLERANCE = 1e-3
SAMPLE_EVERY = 0.01
# Candidate steps for the matched-accuracy search: h = 0.01 / k, so that
# every candidate hits the common sample times t = 0.01 j and t_end exactly.
H_LADDER = tuple(SAMPLE_EVERY / k for k in
                 (1, 2, 4, 5, 8, 10, 16, 20, 25, 32, 40, 50, 64, 80, 100))
TARGET_RATIO_16 = 1.5
TARGET_RATIO_32_UP = 1.0
TARGET_RATIO_MATCHED = 2.0
TARGET_SLOPE = 1.0


def run_ours(n_elements, h, t_end=T_END, output_every=1e-3):
    """Simulate the pendulum with ``ancf_model``.

    Parameters
    ----------
    n_elements : int
        Number of beam elements.
    h : float
        Time step.
    t_end : float
        End time.
    output_every : float
        Output period (rounded to a whole number of steps).

    Returns
    -------
    dict
        Same keys as :func:`exudyn_pendulum.run_exudyn_pendulum`:
        ``t``, ``tip``, ``wall_time`` (time loop, from ``sim.stats``),
        ``n_steps``, ``newton_iterations``; plus ``n_factorizations``,
        ``n_rejected`` and ``total_time`` (``perf_counter`` around
        ``am.simulate``).

    Raises
    ------
    RuntimeError
        If the simulation reports failure (``sim.success`` is False).
    """
    model = am.straight_beam(
        "beam2d", length=LENGTH, n_elements=n_elements,
        youngs_modulus=YOUNGS_MODULUS, density=DENSITY, area=AREA,
        second_moment=SECOND_MOMENT, root="pinned", origin=(0.0, 0.0),
        direction=(1.0, 0.0), strain="elastic-line")
    save_every = max(1, int(round(output_every / h)))
    start = time.perf_counter()
    sim = am.simulate(model, t_end=t_end, dt=h, gravity=(0.0, -GRAVITY),
                      rho_inf=1.0, save_every=save_every)
    total_time = time.perf_counter() - start
    if not sim.success:
        raise RuntimeError(f"ancf_model simulation failed: {sim.message}")
    stats = sim.stats
    return {
        "t": np.asarray(sim.t, dtype=float),
        "tip": np.asarray(sim.tip, dtype=float)[:, :2],
        "wall_time": float(stats["wall_time"]),
        "n_steps": int(stats["n_steps"]),
        "newton_iterations": int(stats["n_newton"]),
        "n_factorizations": int(stats.get("n_factorizations", -1)),
        "n_rejected": int(stats.get("n_rejected", 0)),
        "total_time": total_time,
    }


def run_exudyn(n_elements, h, t_end=T_END, output_every=1e-3):
    """Run :func:`run_exudyn_pendulum`, hiding Exudyn's console messages."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return run_exudyn_pendulum(n_elements, h, t_end=t_end,
                                   output_every=output_every)


CODES = {"ours": run_ours, "exudyn": run_exudyn}


def median_runs(runner, n_elements, h, repeats, output_every=1e-3,
                first=None):
    """Run ``runner`` ``repeats`` times and return the results and median.

    Parameters
    ----------
    runner : callable
        :func:`run_ours` or :func:`run_exudyn`.
    n_elements : int
        Number of elements.
    h : float
        Time step.
    repeats : int
        Total number of runs (including ``first``, if given).
    output_every : float
        Output period.
    first : dict, optional
        A result already obtained with the same arguments; it counts as one
        of the runs.

    Returns
    -------
    tuple
        ``(last_result, median_wall_time)``.
    """
    walls = []
    result = first
    if first is not None:
        walls.append(first["wall_time"])
    while len(walls) < repeats:
        result = runner(n_elements, h, output_every=output_every)
        walls.append(result["wall_time"])
    return result, statistics.median(walls)


def equal_step_table(elements, repeats):
    """Time both codes at h = 1e-4 for each n; print and return the rows."""
    print(f"== Equal step h = {H_EQUAL:g}, t_end = {T_END:g} s, "
          f"median of {repeats} runs ==")
    header = (f"{'n':>4} {'ours [s]':>9} {'us/step':>8} {'us/Newton':>9} "
              f"{'Newt/st':>7} {'fact':>5} {'exu [s]':>8} {'us/step':>8} "
              f"{'us/Newton':>9} {'Newt/st':>7} {'ratio':>6} "
              f"{'|dtip(1)| [m]':>13}")
    print(header)
    rows = []
    for n in elements:
        walls = {"ours": [], "exudyn": []}
        last = {}
        for _ in range(repeats):
            # Alternate the codes so that drifting machine load hits both.
            for name, runner in CODES.items():
                last[name] = runner(n, H_EQUAL)
                walls[name].append(last[name]["wall_time"])
        row = {"n": n}
        for name in CODES:
            res = last[name]
            wall = statistics.median(walls[name])
            row[name] = {
                "wall": wall,
                "us_step": 1e6 * wall / res["n_steps"],
                "us_newton": 1e6 * wall / max(res["newton_iterations"], 1),
                "newton_per_step": res["newton_iterations"] / res["n_steps"],
            }
        row["ratio"] = row["ours"]["wall"] / row["exudyn"]["wall"]
        row["tip_diff"] = float(np.linalg.norm(
            last["ours"]["tip"][-1] - last["exudyn"]["tip"][-1]))
        o, e = row["ours"], row["exudyn"]
        print(f"{n:>4} {o['wall']:>9.3f} {o['us_step']:>8.1f} "
              f"{o['us_newton']:>9.1f} {o['newton_per_step']:>7.2f} "
              f"{last['ours']['n_factorizations']:>5d} "
              f"{e['wall']:>8.3f} {e['us_step']:>8.1f} "
              f"{e['us_newton']:>9.1f} {e['newton_per_step']:>7.2f} "
              f"{row['ratio']:>6.2f} {row['tip_diff']:>13.2e}",
              flush=True)
        rows.append(row)
    return rows


def run_baseline(directory, n_elements, h):
    """:func:`run_ours` with the ``ancf_model`` of checkout ``directory``.

    Runs in a subprocess in ``directory`` whose ``sys.path`` starts with it
    (and this script's folder, for :func:`run_ours` itself); returns the wall
    time of the time loop [s] and the number of steps.
    """
    code = ("import json, sys, ancf_model, pendulum\n"
            "assert ancf_model.__file__.startswith(sys.argv[1]), ancf_model.__file__\n"
            "r = pendulum.run_ours(int(sys.argv[2]), float(sys.argv[3]))\n"
            "print(json.dumps([r['wall_time'], r['n_steps']]))")
    path = os.pathsep.join([str(directory), str(Path(__file__).parent)])
    env = {**os.environ, "PYTHONPATH": path}
    out = subprocess.run([sys.executable, "-c", code, str(directory), str(n_elements), str(h)],
                         env=env, cwd=directory, capture_output=True, text=True, check=True)
    wall, steps = json.loads(out.stdout.splitlines()[-1])
    return wall, steps


def baseline_table(elements, repeats, directory):
    """us/step of our library now and of the one in ``directory``, alternating."""
    directory = Path(directory).resolve()
    print(f"== Before/after: us/step at h = {H_EQUAL:g}, median of {repeats} runs; "
          f"before = {directory} ==")
    print(f"{'n':>4} {'now':>8} {'before':>8} {'now/before':>10}")
    for n in elements:
        now, before = [], []
        for _ in range(repeats):
            res = run_ours(n, H_EQUAL)
            now.append(1e6 * res["wall_time"] / res["n_steps"])
            wall, steps = run_baseline(directory, n, H_EQUAL)
            before.append(1e6 * wall / steps)
        a, b = statistics.median(now), statistics.median(before)
        print(f"{n:>4} {a:>8.1f} {b:>8.1f} {a / b:>10.3f}", flush=True)


def scaling_slopes(rows):
    """Print and return the log-log slope of us/step against n per code."""
    n = np.array([row["n"] for row in rows], dtype=float)
    slopes = {}
    if len(n) < 2:
        return slopes
    for name in CODES:
        us = np.array([row[name]["us_step"] for row in rows])
        slopes[name] = float(np.polyfit(np.log(n), np.log(us), 1)[0])
    print(f"log-log slope of us/step vs n ({n.astype(int).tolist()}): "
          f"ours {slopes['ours']:.2f}, exudyn {slopes['exudyn']:.2f}")
    return slopes


def _sample(result, grid):
    """Return the tip positions of ``result`` at the times ``grid``."""
    t = result["t"]
    idx = np.clip(np.searchsorted(t, grid - 1e-9), 0, len(t) - 1)
    if not np.allclose(t[idx], grid, atol=1e-8, rtol=0.0):
        raise ValueError("output times do not contain the sample grid")
    return result["tip"][idx]


def largest_accurate_step(name, n_elements, h_ref, ladder):
    """Find the largest step of ``ladder`` within tolerance of the reference.

    The ladder is scanned from the largest step down; the first step whose
    tip trajectory (sampled every 0.01 s) stays within
    :data:`TIP_TOLERANCE` of the code's own run at ``h_ref`` is returned.

    Returns
    -------
    tuple
        ``(h, result, error)`` or ``(None, None, None)`` if no step passes.
    """
    runner = CODES[name]
    grid = np.arange(0.0, T_END + 0.5 * SAMPLE_EVERY, SAMPLE_EVERY)
    reference = _sample(runner(n_elements, h_ref,
                               output_every=SAMPLE_EVERY), grid)
    for h in sorted(ladder, reverse=True):
        try:
            result = runner(n_elements, h, output_every=SAMPLE_EVERY)
            error = float(np.max(np.linalg.norm(
                _sample(result, grid) - reference, axis=1)))
        except Exception as exc:  # noqa: BLE001 - a diverged run just fails
            print(f"   {name:>6} h = {h:.4g}: failed ({type(exc).__name__})")
            continue
        passed = bool(error <= TIP_TOLERANCE)
        print(f"   {name:>6} h = {h:.4g}: max tip error {error:.2e} m"
              f" {'<= tol' if passed else '> tol'}", flush=True)
        if passed:
            return h, result, error
    return None, None, None


def matched_accuracy(elements, repeats, h_ref):
    """Compare the codes at their largest accurate steps; return results."""
    print(f"== Matched accuracy: largest h = 0.01/k with max |tip - tip_ref|"
          f" <= {TIP_TOLERANCE:g} m over t in [0, 1] (h_ref = {h_ref:g}) ==")
    results = []
    for n in elements:
        print(f" n = {n}:")
        entry = {"n": n}
        for name, runner in CODES.items():
            h, first, error = largest_accurate_step(name, n, h_ref, H_LADDER)
            if h is None:
                entry[name] = None
                continue
            _, wall = median_runs(runner, n, h, repeats,
                                  output_every=SAMPLE_EVERY, first=first)
            entry[name] = {"h": h, "error": error, "wall": wall}
        if entry["ours"] and entry["exudyn"]:
            entry["ratio"] = entry["ours"]["wall"] / entry["exudyn"]["wall"]
            o, e = entry["ours"], entry["exudyn"]
            print(f" n = {n}: ours h = {o['h']:.4g} ({o['wall']:.3f} s), "
                  f"exudyn h = {e['h']:.4g} ({e['wall']:.3f} s), "
                  f"ratio ours/exudyn = {entry['ratio']:.2f}")
        else:
            entry["ratio"] = None
            print(f" n = {n}: no accurate step found for at least one code")
        results.append(entry)
    return results


def print_targets(rows, slopes, matched):
    """Print the issue's targets with PASS/FAIL."""
    print("== Targets ==")
    checks = []
    for row in rows:
        if row["n"] == 16:
            checks.append((f"ratio at n = 16, h = 1e-4 <= {TARGET_RATIO_16}",
                           row["ratio"], row["ratio"] <= TARGET_RATIO_16))
        elif row["n"] >= 32:
            checks.append((f"ratio at n = {row['n']}, h = 1e-4 <= "
                           f"{TARGET_RATIO_32_UP}", row["ratio"],
                           row["ratio"] <= TARGET_RATIO_32_UP))
    for entry in matched:
        ratio = entry["ratio"]
        checks.append((f"ratio at matched accuracy, n = {entry['n']} <= "
                       f"{TARGET_RATIO_MATCHED}", ratio,
                       ratio is not None and ratio <= TARGET_RATIO_MATCHED))
    if "ours" in slopes:
        checks.append((f"slope of log(us/step) vs log(n) <= {TARGET_SLOPE}",
                       slopes["ours"], slopes["ours"] <= TARGET_SLOPE))
    for label, value, passed in checks:
        shown = "n/a" if value is None else f"{value:.2f}"
        print(f"  {'PASS' if passed else 'FAIL'}  {label}: {shown}")


def warm_up():
    """Run both codes once on a tiny problem (imports, caches)."""
    for runner in CODES.values():
        runner(2, 1e-3, t_end=0.01)


def main(argv=None):
    """Parse arguments and run the benchmark."""
    parser = argparse.ArgumentParser(
        description="Flexible pendulum: ancf_model vs Exudyn.")
    parser.add_argument("--repeats", type=int, default=3,
                        help="runs per timing; the median is reported "
                             "(default 3, at least 3 recommended)")
    parser.add_argument("--elements", type=int, nargs="+", default=None,
                        help="numbers of elements (default 8 16 32 64 128; "
                             "8 16 32 with --quick)")
    parser.add_argument("--baseline", metavar="DIR", default=None,
                        help="also time the library of the checkout DIR (before/after)")
    parser.add_argument("--quick", action="store_true",
                        help="small run (< 1 min): fewer n, matched "
                             "accuracy for n = 16 only, h_ref = 5e-5")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    if args.elements is None:
        args.elements = [8, 16, 32] if args.quick else [8, 16, 32, 64, 128]
    matched_n = [16] if args.quick else [16, 32]
    h_ref = 5e-5 if args.quick else 2.5e-5

    start = time.perf_counter()
    warm_up()
    rows = equal_step_table(args.elements, args.repeats)
    if args.baseline is not None:
        baseline_table(args.elements, args.repeats, args.baseline)
    slopes = scaling_slopes(rows)
    matched = matched_accuracy(matched_n, args.repeats, h_ref)
    print_targets(rows, slopes, matched)
    print(f"total benchmark time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
