"""Library demo: the very flexible pendulum with ancf_model alone.

Prints tip positions and the energy balance, writes ``dist/pendulum.png``
(deformed shapes drawn with the Hermite shape functions at labelled times,
the tip path, the energy balance).
Run: ``python examples/pendulum.py [--elements 16] [--dt 1e-4] [--plot FILE]``.
"""
import argparse
from pathlib import Path

import numpy as np

import ancf_model as am


def run(n_elements: int = 16, dt: float = 1e-4, t_end: float = 1.0, plot=None,
        progress: bool = False):
    """Simulate and report; returns the :class:`ancf_model.SimulationResult`."""
    model = am.straight_beam("beam2d", length=1.2, n_elements=n_elements,
                             youngs_modulus=0.7e6, density=5540.0, area=0.0018,
                             second_moment=1.215e-8, root="pinned")
    sim = am.simulate(model, t_end=t_end, dt=dt, gravity=(0.0, -9.81), rho_inf=1.0,
                      save_every=max(1, round(1e-3 / dt)), progress=progress)
    for t in np.arange(0.0, t_end + 1e-9, 0.25):
        k = np.argmin(np.abs(sim.t - t))
        print(f"t = {sim.t[k]:5.2f} s  tip = ({sim.tip[k, 0]: .4f}, {sim.tip[k, 1]: .4f}) m")
    drift = np.max(np.abs(sim.energy - sim.energy[0]))
    print(f"energy drift {drift:.2e} J = {drift / sim.energies['kinetic'].max():.1e} of peak "
          f"kinetic; {sim.stats['n_steps']} steps in {sim.stats['wall_time']:.2f} s")
    if plot:
        from ancf_model import plotting
        fig = plotting.plot_simulation(sim, model, times=np.linspace(0.0, t_end, 6),
                                       title=f"Very flexible pendulum, {n_elements} elements "
                                             f"(ancf_model.simulate, h = {dt:g} s)")
        Path(plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(plot, dpi=80)
        print(f"wrote {plot}")
    return sim


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--elements", type=int, default=16)
    p.add_argument("--dt", type=float, default=1e-4)
    p.add_argument("--plot", default=str(Path(__file__).resolve().parents[1] / "dist"
                                         / "pendulum.png"), help="figure to write")
    p.add_argument("--progress", action="store_true", help="show a progress bar (tqdm)")
    a = p.parse_args()
    run(a.elements, a.dt, plot=a.plot, progress=a.progress)
