"""progress=True shows a bar and changes nothing (bit for bit)."""
import numpy as np
import pytest

import ancf_model as am

pytest.importorskip("tqdm")


def beam():
    return am.straight_beam("beam2d", length=1.2, n_elements=4, youngs_modulus=0.7e6,
                            density=5540.0, area=0.0018, second_moment=1.215e-8,
                            root="pinned")


def test_simulate_with_progress_is_bit_identical(capsys):
    model = beam()
    quiet = am.simulate(model, t_end=0.05, dt=1e-3, gravity=(0.0, -9.81))
    shown = am.simulate(model, t_end=0.05, dt=1e-3, gravity=(0.0, -9.81), progress=True)
    assert np.array_equal(quiet.q, shown.q) and np.array_equal(quiet.v, shown.v)
    assert np.array_equal(quiet.energy, shown.energy)
    assert "step" in capsys.readouterr().err


def test_load_history_with_progress_is_bit_identical_and_follows_mattiasson(capsys):
    model = am.straight_beam("beam2d", length=2.0, n_elements=8, youngs_modulus=2.07e11,
                             density=7800.0, area=1e-4, second_moment=1e-8 / 12)
    load = {-1: (0.0, -model.EI / model.length**2)}
    quiet = am.load_history(model, [0, 1, 2], forces=load)
    shown = am.load_history(model, [0, 1, 2], forces=load, progress=True)
    assert quiet.success and np.array_equal(quiet.tip, shown.tip)
    assert "load step" in capsys.readouterr().err
    # lam = 2: Mattiasson's v/L = 0.49346 (8 elements: within 1e-3)
    assert -quiet.tip[-1, 1] / 2.0 == pytest.approx(0.49346, abs=1e-3)


def test_load_history_reports_the_failing_factor():
    model = am.straight_beam("beam2d", length=1.0, n_elements=4, youngs_modulus=1e9,
                             density=1e3, area=1e-4, second_moment=1e-9)
    # lam = 10 in one Newton-limited step cannot converge; the zero load can
    hist = am.load_history(model, [0.0, 10.0], forces={-1: (0.0, -1.0)}, max_cuts=0,
                           max_iter=2)
    assert not hist.success and "load factor 10" in hist.message
    assert hist.load_factor.tolist() == [0.0] and hist.tip.shape == (1, 2)


def test_load_history_validates_factors():
    with pytest.raises(ValueError, match="factors"):
        am.load_history(beam(), [], forces={-1: (0.0, -1.0)})
