"""The ``ancf`` command line: help, exit codes, usage errors, FMU failures."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fmu_helpers import fmu2d, fmu2d_pythonfmu  # noqa: F401
from fmu_src.cli import main

ROOT = Path(__file__).resolve().parents[1]


def exit_code(argv) -> int:
    """``main``'s return value, or the code of the SystemExit argparse raised."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


@pytest.mark.parametrize("argv", [["--help"], ["simulate", "--help"], ["static", "--help"],
                                  ["examples", "--help"], ["build", "--help"],
                                  ["sweep", "--help"]])
def test_help_works(argv, capsys):
    assert exit_code(argv) == 0
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps at the terminal width
    assert out.startswith("usage: ancf")
    # the issue: defaults and units in every help, the exit codes documented
    expected = {"--help": ["Exit codes: 0 success; 1 the FMU returned", "2 usage error"],
                "simulate": ["[s]", "default", "--set NAME=VALUE", "Exits 1"],
                "static": ["length along x [m] (default: 2.0 for a beam, 1.0 for a plate)",
                           "[Pa]", "(default: 16)", "Exits 1", "plate48", "[N/m]",
                           "(default: left=clamped"],
                "build": ["(default: 8)", "(default: beam2d)"],
                "sweep": ["stop time [s]", "(default: 8)", "Exits 1"]}.get(argv[0], [])
    for text in expected:
        assert text in out, text


def test_static_prints_the_tip_of_mattiassons_cantilever(capsys, tmp_path):
    table = tmp_path / "t.csv"
    assert exit_code(["static", "--steps", "2", "--output", str(table),
                      "--no-progress"]) == 0
    assert "tip.y [m]" in capsys.readouterr().out
    rows = np.loadtxt(table, delimiter=",", skiprows=1)
    # lam = 10: v/L = 0.81061, u/L = 0.55500 (Mattiasson 1981); 16 elements within 5e-4
    assert -rows[-1, 2] / 2.0 == pytest.approx(0.81061, abs=5e-4)
    assert 1.0 - rows[-1, 1] / 2.0 == pytest.approx(0.55500, abs=5e-4)


PLATE = ["static", "--element", "plate48", "--no-progress"]


@pytest.mark.parametrize("element, rel", [
    # the bicubic Hermite plate holds the beam's cubic deflection exactly; what is left is
    # the geometric nonlinearity, ~(w/L)^2 = 1.3e-8 (measured -1.5e-8)
    ("plate48", 1e-6),
    # non-conforming elements at 4 x 2 cells: measured +5.2e-5 (plate36), -0.61 %
    # (triangle27, Specht's, converging from below); bounds about twice that
    ("plate36", 1e-4),
    ("triangle27", 1e-2)])
def test_static_plate_strip_under_an_end_line_load_is_a_cantilever(element, rel, tmp_path,
                                                                  capsys):
    """Clamped strip, free end line load q: w = q L^3 / (3 D), D = E h^3/(12 (1 - nu^2)).

    nu = 0, so that the plate's D is the beam's E h^3/12 whatever the anticlastic
    curvature of the free long edges does; w/L = 1.1e-4, the small-deflection limit.
    """
    table = tmp_path / "t.csv"
    argv = ["static", "--element", element, "--nx", "4", "--ny", "2", "--length", "1",
            "--width", "0.2", "--thickness", "0.01", "--youngs-modulus", "7e10",
            "--poisson-ratio", "0", "--edge-load", "0", "0", "-2", "--steps", "1",
            "--output", str(table), "--no-progress"]
    assert exit_code(argv) == 0
    out = capsys.readouterr().out
    assert "tip.z [m]" in out and "D = E h^3/(12 (1 - nu^2)) = 5833.33 N m" in out
    rows = np.loadtxt(table, delimiter=",", skiprows=1)
    bending = 7e10 * 0.01**3 / 12.0
    assert rows[-1, 3] == pytest.approx(-2.0 * 1.0**3 / (3.0 * bending), rel=rel)
    # the tip stays on the centre line: to round-off on the symmetric rectangles; the
    # triangles' diagonals break the symmetry (measured 4.9e-11 m, 4e-7 of w)
    assert rows[-1, 2] == pytest.approx(0.1, abs=1e-9)


def test_static_plate_is_the_librarys_load_history(tmp_path, capsys):
    """Follower pressure and a tip force in 3 steps: the CLI maps options to library calls."""
    import ancf_model as am
    table, picture = tmp_path / "t.csv", tmp_path / "s.png"
    # negative numbers in exponent form are values, not options (argparse < 3.13 took
    # "-3e2" for an option)
    argv = PLATE + ["--pressure", "-3e2", "--tip-force", "0", "0", "-5E1", "--steps", "3",
                    "--support", "left=clamped", "--support", "bottom=simply-supported",
                    "--output", str(table)]
    assert exit_code(argv + ["--plot", str(picture)]) == 0
    assert "pressure -300 Pa; tip force (0, 0, -50) N" in capsys.readouterr().out
    rows = np.loadtxt(table, delimiter=",", skiprows=1)
    plate = am.rectangular_plate("plate48", length=1.0, width=0.5, thickness=0.01, nx=4,
                                 ny=2, youngs_modulus=7e10, poisson_ratio=0.33,
                                 density=2700.0, supports={"left": "clamped",
                                                           "bottom": "simply-supported"})
    hist = am.load_history(plate, np.linspace(0.0, 1.0, 4), pressure=-300.0,
                           forces={plate.tip_node: (0.0, 0.0, -50.0)})
    # the same calls: equal to the 12 digits the table is written with
    assert np.allclose(rows[:, 1:], hist.tip, rtol=1e-11, atol=1e-13)
    # and the library's history is solve_static at the full load from the reference
    full = am.solve_static(plate, pressure=-300.0, forces={plate.tip_node: (0, 0, -50.0)})
    assert hist.tip[-1] == pytest.approx(full.tip, abs=1e-9)  # Newton tol 1e-10 of L
    assert rows[-1, 3] < -1e-3 and picture.stat().st_size > 0


def test_static_plate_that_cannot_carry_the_load_exits_1(capsys):
    # 1e100 N/m on one 2-element strip: Newton diverges at every cut of the increment
    argv = PLATE + ["--nx", "1", "--edge-load", "0", "0", "1e100", "--steps", "1"]
    with np.errstate(all="ignore"):
        assert exit_code(argv) == 1
    captured = capsys.readouterr()
    assert "ancf static: error: stopped at load factor 1" in captured.err
    assert "diverge" in captured.err
    # the one equilibrium found, the unloaded plate, is printed
    assert captured.out.splitlines()[-1].split() == ["0.0000", "1", "0.25", "0"]


@pytest.mark.parametrize("argv, text", [
    (["static", "--length", "-1"], "--length: must be a finite number > 0"),
    (PLATE + ["--lam", "3"], "--lam: an option of beams, not of plate48"),
    (["static", "--width", "1"], "--width: an option of plates, not of beam2d"),
    (PLATE, "plate48 needs a load: --pressure"),
    (PLATE + ["--pressure", "1", "--support", "middle=clamped"], "must be EDGE=KIND"),
    (PLATE + ["--pressure", "1", "--poisson-ratio", "0.5"], "must be a number in [0, 0.5)"),
    (PLATE + ["--ny", "3", "--tip-force", "0", "0", "1"], "odd --ny"),
    (PLATE + ["--tip-force", "0", "1"], "plate48 needs 3 components"),
    (["static", "--tip-force", "1", "2", "3"], "needs 2 components"),
    (["static", "--lam", "1", "--tip-force", "0", "1"], "not allowed with"),
    (["static", "--plot", "x.gif"], "must end in .png"),
    (["simulate", "no_such.fmu"], "is not a file"),
    (["examples", "no_such_example"], "no example 'no_such_example'"),
    (["frobnicate"], "invalid choice"),
])
def test_usage_errors_exit_2_with_a_message(argv, text, capsys):
    assert exit_code(argv) == 2
    assert text in capsys.readouterr().err


def test_an_mp4_without_ffmpeg_is_a_usage_error_before_the_run(monkeypatch, capsys):
    from ancf_model import animation
    argv = ["simulate", "--animate", "run.mp4", "no_such.fmu"]  # parsed in this order
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # no bundled one either
    assert exit_code(argv) == 2
    assert "needs the ffmpeg program" in capsys.readouterr().err
    monkeypatch.setattr(animation.shutil, "which", lambda name: f"/usr/bin/{name}")
    assert exit_code(argv) == 2  # accepted; the missing FMU is the error now
    assert "is not a file" in capsys.readouterr().err


def test_simulate_writes_an_mp4_of_the_recorded_rows(fmu2d, tmp_path, capsys):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    movie = tmp_path / "r.mp4"
    argv = ["simulate", str(fmu2d), "--stop-time", "0.02", "--set", "support=2",
            "--animate", str(movie), "--no-progress"]
    assert exit_code(argv) == 0
    assert f"wrote {movie} (21 frames)" in capsys.readouterr().err
    # 21 rows (t = 0 ... 0.02 s every 1 ms), one frame each, at animate's 20 frames/s:
    # 1.05 s (ffmpeg reports the duration to 10 ms; 1e-9 absorbs the float of 1.05)
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(movie))
    assert frames == 21 and seconds == pytest.approx(21 / 20, abs=1e-9)


def test_simulate_good_run_exits_0(fmu2d, tmp_path, capsys):
    out, fig = tmp_path / "r.csv", tmp_path / "r.png"
    argv = ["simulate", str(fmu2d), "--stop-time", "0.02", "--output", str(out),
            "--set", "support=2", "--plot", str(fig), "--no-progress"]
    assert exit_code(argv) == 0
    assert "finished at t = 0.02 s" in capsys.readouterr().out
    rows = np.genfromtxt(out, delimiter=",", names=True)
    assert rows.size == 21 and rows["time"][-1] == pytest.approx(0.02)
    assert fig.stat().st_size > 0


def test_simulate_discard_exits_1_saying_when_and_why(fmu2d, tmp_path, capsys):
    out = tmp_path / "r.csv"
    argv = ["simulate", str(fmu2d), "--set", "node[9].F_y=1e30", "--output", str(out),
            "--quiet", "--no-progress"]
    assert exit_code(argv) == 1
    err = capsys.readouterr().err
    assert "fmi2Discard" in err and "from t = 0 s to 0.001 s" in err
    assert "Newton did not converge" in err          # the FMU's reason
    assert np.genfromtxt(out, delimiter=",", names=True).size == 1  # what was recorded


def test_simulate_error_and_fatal_exit_1_saying_why(fmu2d, fmu2d_pythonfmu, capsys):
    argv = ["simulate", "--set", "youngs_modulus=-1", "--stop-time", "0.01", "--quiet"]
    # the native binary: fmi2Error, with the slave's reason
    assert exit_code(argv[:1] + [str(fmu2d)] + argv[1:]) == 1
    err = capsys.readouterr().err
    assert "fmi2Error: initialization at t = 0 s" in err and "youngs_modulus = -1" in err
    # PythonFMU's binary: every exception is fmi2Fatal, its message only with logging on
    assert exit_code(argv[:1] + [str(fmu2d_pythonfmu)] + argv[1:]) == 1
    err = capsys.readouterr().err
    assert "fmi2Fatal: initialization at t = 0 s" in err and "--debug-logging" in err
    assert exit_code(argv[:1] + [str(fmu2d_pythonfmu)] + argv[1:] + ["--debug-logging"]) == 1
    assert "youngs_modulus = -1" in capsys.readouterr().err


def test_simulate_bad_set_name_is_a_usage_error(fmu2d, capsys):
    assert exit_code(["simulate", str(fmu2d), "--set", "node[9].Fy=1"]) == 2
    err = capsys.readouterr().err
    assert "no variable 'node[9].Fy'" in err and "node[9].F_y" in err
    assert exit_code(["simulate", str(fmu2d), "--set", "tip.x=1"]) == 2
    assert "cannot be set" in capsys.readouterr().err
    assert exit_code(["simulate", str(fmu2d), "--set", "support=two"]) == 2
    assert "not a valid Integer" in capsys.readouterr().err


def test_simulate_input_file(fmu2d, tmp_path, capsys):
    signals = tmp_path / "in.csv"
    signals.write_text('"time","node[9].F_y"\n0,0\n1,-1\n')
    out = tmp_path / "r.csv"
    assert exit_code(["simulate", str(fmu2d), "--stop-time", "0.01", "--input-file",
                      str(signals), "--set", "support=2", "--output", str(out)]) == 0
    # stdout is the summary alone: fmpy's "missing input" line for each of the other
    # inputs (they keep their start values) is not shown
    assert capsys.readouterr().out.startswith("finished at t = 0.01 s")
    bad = tmp_path / "bad.csv"
    bad.write_text('"time","tip.x"\n0,0\n1,1\n')
    assert exit_code(["simulate", str(fmu2d), "--input-file", str(bad)]) == 2
    assert "not inputs: tip.x" in capsys.readouterr().err


def test_the_process_exit_code_of_a_discard_run(fmu2d, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-m", "fmu_src.cli", "simulate", str(fmu2d),
                          "--set", "node[9].F_y=1e30", "--quiet"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 1, run.stderr
    assert "at t = 0" in run.stderr or "from t = 0 s" in run.stderr


def test_examples_are_listed(capsys):
    assert exit_code(["examples"]) == 0
    out = capsys.readouterr().out
    assert "demo_fmu" in out and "pendulum" in out


def test_an_examples_options_are_its_own(capfd, tmp_path):
    # the example's --help, not ancf's (the script runs in a subprocess: capfd)
    assert exit_code(["examples", "rollup_beam", "--help"]) == 0
    out = capfd.readouterr().out
    assert "--steps" in out and "--output DIR" in out
    assert exit_code(["examples", "rollup_beam", "--no-such-option"]) == 2
