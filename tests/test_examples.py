"""The examples run (as in scikit-fem, examples are exercised by tests)."""
import importlib.util
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pendulum_example_conserves_energy(tmp_path, capsys):
    sim = load("pendulum").run(n_elements=4, dt=1e-3, t_end=0.5, plot=tmp_path / "p.png")
    assert sim.success and (tmp_path / "p.png").stat().st_size > 0
    # rho_inf = 1 conserves energy to the midpoint-rule error: 1e-3 of peak kinetic
    # energy is the bound for the pendulum (measured ~1e-5 here)
    drift = np.max(np.abs(sim.energy - sim.energy[0]))
    assert drift < 1e-3 * sim.energies["kinetic"].max()
    assert "tip =" in capsys.readouterr().out


def test_demo_builds_and_simulates_the_default_fmu(tmp_path, capsys):
    result = load("demo_fmu").run(tmp_path, stop_time=0.2, plot=True)
    assert (tmp_path / "AncfBeam2D.fmu").exists() and (tmp_path / "demo_pendulum.png").exists()
    # the tip of the horizontally released, very flexible beam is in nearly free fall
    # for the first ~0.2 s: y = -g t^2 / 2 = -0.196 m; +-50 % only checks the demo ran
    # the pendulum (the physics is checked in test_dynamics_benchmarks.py)
    assert -0.3 < result["tip.y"][-1] < -0.1
    assert "tip.x [m]" in capsys.readouterr().out
