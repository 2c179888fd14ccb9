"""The examples run (as in scikit-fem, examples are exercised by tests).

Each gallery script (``fmu_src.cli.commands.GALLERY``) runs here on a smaller or
shorter case than its default and is checked against one physical number from
an independent reference; every one writes its figure and table into the given
folder and nothing into the current one.
"""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DATA = Path(__file__).resolve().parent / "data"


def load(name):
    """Import ``examples/NAME.py`` (with examples/ on the path for its ``_gallery``)."""
    if str(EXAMPLES) not in sys.path:
        sys.path.insert(0, str(EXAMPLES))
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def folders(tmp_path, monkeypatch):
    """``(output, cwd)``: the example's --output folder and an empty current folder."""
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    yield tmp_path / "out", cwd
    assert list(cwd.iterdir()) == []  # nothing written into the current folder


def written(output, *names):
    """Whether every named file is in ``output`` and not empty."""
    return all((output / n).stat().st_size > 0 for n in names)


def test_the_gallery_list_names_existing_scripts():
    from fmu_src.cli.commands import GALLERY
    assert all((EXAMPLES / f"{name}.py").is_file() for name in GALLERY)


def test_pendulum_example_conserves_energy(folders, capsys):
    output, _ = folders
    sim = load("pendulum").run(n_elements=4, dt=1e-3, t_end=0.5, output=output)
    assert sim.success and written(output, "pendulum.png", "pendulum.csv")
    # rho_inf = 1 conserves energy to the midpoint-rule error: 1e-3 of peak kinetic
    # energy is the bound for the pendulum (measured ~1e-5 here)
    drift = np.max(np.abs(sim.energy - sim.energy[0]))
    assert drift < 1e-3 * sim.energies["kinetic"].max()
    assert "tip =" in capsys.readouterr().out


def test_cantilever_family_matches_mattiasson(folders):
    output, _ = folders
    out = load("cantilever_family").run(n_elements=16, output=output)
    assert written(output, "cantilever_family.png", "cantilever_family.csv")
    table = np.loadtxt(DATA / "mattiasson1981_elastica.csv", delimiter=",", comments="#")
    # v/L at lam = 10 (0.81061): the bound of test_static_benchmarks, 3e-4 (measured
    # 1.4e-4 with 16 elements; 8 elements are 2.1e-3 off, the h^4 rate)
    assert out["v"][10] == pytest.approx(table[9, 2], abs=3e-4)


def test_rollup_beam_closes_the_circle(folders):
    output, _ = folders
    out = load("rollup_beam").run(n_elements=16, n_steps=4, output=output)
    assert written(output, "rollup_beam.png", "rollup_beam.csv")
    # M = 2 pi EI/L: the tip back at the root within the 1e-3 L (measured
    # 1.06e-4 L with 16 elements, the same in 4 or 16 moment steps)
    assert out["gap"] < 1e-3


def test_rollup_plate_closes_the_circle(folders):
    output, _ = folders
    out = load("rollup_plate").run(nx=8, n_levels=8, output=output)
    assert written(output, "rollup_plate.png", "rollup_plate.csv")
    length = 12.0
    # half the moment: a semicircle, the tip at x = 0, z = -2 L/pi (nu = 0: beam
    # theory); 8 x 2 plate48 measured 2.5e-5 L away, 1e-4 L allows the cubic arc error
    np.testing.assert_allclose(out["tip"][4, [0, 2]], (0.0, -2 * length / np.pi),
                               rtol=0, atol=1e-4 * length)
    # the full moment closes the circle: measured 1.7e-3 L on 8 x 2 (3.6e-4 L on 16 x 2,
    # the default); 5e-3 L bounds the coarse mesh's arc error
    assert out["gap"] < 5e-3


def test_sze_strip_follows_the_paper(folders):
    output, _ = folders
    out = load("sze_strip").run(nx=8, output=output, every=5)
    assert written(output, "sze_strip.png", "sze_strip.csv")
    table = np.loadtxt(DATA / "sze2004_strip.csv", delimiter=",", comments="#")
    # w_tip at P_max = 4 (6.698; the paper's 16 x 1 shells): the 1 % bar;
    # 8 x 2 plate48 measured 0.06 %
    assert out["w"][-1] == pytest.approx(table[-1, 2], rel=1e-2)


def test_cable_pendulum_conserves_angular_momentum(folders):
    output, _ = folders
    module = load("cable_pendulum_3d")
    sim, model, lz = module.run(n_elements=4, dt=1e-3, t_end=0.5, output=output)
    assert sim.success and written(output, "cable_pendulum_3d.png", "cable_pendulum_3d.csv")
    # rigid turn at omega about z: L_z(0) = rho A omega L^3/3 (the consistent mass
    # integrates x^2 exactly: round-off)
    rho_a, length = 5540.0 * 0.0018, 1.2
    assert lz[0] == pytest.approx(rho_a * module.OMEGA * length**3 / 3, rel=1e-12)
    # no moment about z (gravity along z, the pin at the origin): L_z is conserved;
    # measured 2e-10 (the Newton tolerance), 1e-6 is far below the cable's motion
    # (the tip falls 1.2 m) and the energy drift (1.8e-5)
    assert np.max(np.abs(lz / lz[0] - 1.0)) < 1e-6
    assert np.ptp(sim.tip[:, 2]) > 1.0 and np.ptp(sim.tip[:, 1]) > 0.5  # it moved in 3D


def test_demo_builds_and_simulates_the_default_fmu(tmp_path, capsys):
    result = load("demo_fmu").run(tmp_path, stop_time=0.2, plot=True)
    assert (tmp_path / "AncfBeam2D.fmu").exists() and (tmp_path / "demo_pendulum.png").exists()
    # the tip of the horizontally released, very flexible beam is in nearly free fall
    # for the first ~0.2 s: y = -g t^2 / 2 = -0.196 m; +-50 % only checks the demo ran
    # the pendulum (the physics is checked in test_dynamics_benchmarks.py)
    assert -0.3 < result["tip.y"][-1] < -0.1
    assert "tip.x [m]" in capsys.readouterr().out


def test_plate_pendulum_example_conserves_energy(folders, capsys):
    output, _ = folders
    sim = load("plate_pendulum").run(nx=4, ny=2, dt=1e-3, t_end=0.2, output=output)
    assert written(output, "plate_pendulum.png", "plate_pendulum.csv")
    # the far edge falls (soft plate, nearly free fall for the first 0.2 s: g t^2 / 2 =
    # 0.196 m; -50 % .. +10 % only checks the run, the physics is tests/test_plates.py's)
    assert -0.22 < sim.tip[-1, 2] < -0.1
    # rho_inf = 1: 1e-3 of the peak kinetic energy, the pendulum's bound (measured 2e-5)
    assert np.max(np.abs(sim.energy - sim.energy[0])) < 1e-3 * sim.energies["kinetic"].max()
    assert "far corners" in capsys.readouterr().out


def test_cosim_cart_moves_the_cart_as_its_monolithic_run(tmp_path_factory):
    from fmu_helpers import cosim_cart_run
    # ``ancf examples cosim_cart`` on the case of tests/test_cosim_ssp.py (0.1 s, 2
    # elements), so the session runs it once for both modules
    output, result, stdout, cwd = cosim_cart_run(tmp_path_factory, 0.1, 2)
    assert written(output, "CartBeam.ssp", "cart_beam.json", "cart_beam.png")
    assert list(cwd.iterdir()) == []
    assert "iterative" in stdout
    # the cart moves only by the beam's reaction, so its travel is the coupling's number:
    # 1.84e-3 m at 0.1 s in the monolithic library model (beam + point-mass root on a
    # rail).  The iterative master converges each step's coupling; left is the hold's
    # half-step lag of the root acceleration, first order in the 1 ms step (README,
    # observed orders): 1 % of the travel bounds it (measured 0.11 %)
    mono, cosim = result["monolithic"]["cart_x"][-1], result["iterative"]["cart_x"][-1]
    # it moved, along +x: the falling beam's centre of mass swings towards the root and
    # the horizontal momentum of cart + beam stays 0
    assert mono > 1e-3
    assert cosim == pytest.approx(mono, rel=1e-2)
