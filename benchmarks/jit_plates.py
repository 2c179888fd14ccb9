"""The compiled time loop on the Kirchhoff plates (issue 10's coverage) against the numpy path.

A steel-like plate 1 m x 0.6 m x 10 mm (E = 2.1 GPa, nu = 0.3, rho = 7800 kg/m^3,
Kelvin-Voigt damping 1e-3 s), clamped along x = 0, falls under gravity for
``--t-end`` seconds in steps of 1 ms (rho_inf = 1), for each element and mesh
(each with the banded solver: the compiled loop covers those; wider bands go
to SuperLU on the numpy path, and ``stats["jit_reason"]`` says so).  Printed per
case: the time loop's wall time (``stats["wall_time"]``) of both paths, medians of
``--repeats`` interleaved runs in this process, the ratio numba/numpy, Newton
iterations per step and the largest tip difference of the two paths.  There is
no Exudyn column: Exudyn has no thin Kirchhoff ANCF plate to compare with.

Usage: ``python benchmarks/jit_plates.py [--repeats 3] [--t-end 0.1]``
"""
import argparse
import os
import statistics
import time

import numpy as np

import ancf_model as am

CASES = (("plate48", 2, 2), ("plate48", 4, 2), ("plate36", 4, 4), ("triangle27", 4, 2),
         ("triangle27", 6, 4))


def plate(element, nx, ny):
    return am.rectangular_plate(element, length=1.0, width=0.6, thickness=0.01, nx=nx,
                                ny=ny, youngs_modulus=2.1e9, poisson_ratio=0.3,
                                density=7800.0, supports={"left": "clamped"}, damping=1e-3)


def run(model, t_end, jit):
    sim = am.simulate(model, t_end, 1e-3, gravity=(0.0, 0.0, -9.81), jit=jit)
    assert sim.success and sim.stats["path"] == ("numba" if jit else "numpy"), sim.stats
    return sim


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=0.1)
    args = parser.parse_args(argv)
    print(f"numba {am.jit.numba_version()}, {time.strftime('%Y-%m-%d %H:%M')}, load average "
          f"{os.getloadavg()[0]:.2f}; {args.t_end} s in 1 ms steps, medians of "
          f"{args.repeats} interleaved runs: wall time of the time loop [s]")
    print(f"{'element':>11} {'mesh':>5} {'DOF':>5} {'band':>4} {'numba':>7} {'numpy':>7} "
          f"{'ratio':>6} {'Newton/step':>11} {'|dtip| [m]':>10}")
    for element, nx, ny in CASES:
        model = plate(element, nx, ny)
        run(model, 2e-3, True)  # compiled (or loaded from the cache) before the clock
        walls, sims = {True: [], False: []}, {}
        for _ in range(args.repeats):
            for jit in (True, False):
                sims[jit] = run(model, args.t_end, jit)
                walls[jit].append(sims[jit].stats["wall_time"])
        med = {k: statistics.median(v) for k, v in walls.items()}
        fast = sims[True]
        dtip = float(np.max(np.abs(fast.tip - sims[False].tip)))
        newton = fast.stats["n_newton"] / fast.stats["n_steps"]
        print(f"{element:>11} {nx}x{ny:<3} {model.n_red:5d} {model.pattern.u:4d} "
              f"{med[True]:7.3f} {med[False]:7.3f} {med[True] / med[False]:6.2f} "
              f"{newton:11.2f} {dtip:10.1e}", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
