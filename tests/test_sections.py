"""Cross-section helpers against the hand formulas."""
import math

import pytest

import ancf_model as am


def test_rectangle_matches_b_h_cubed_over_12():
    s = am.rectangle(0.03, 0.01)
    assert s.area == pytest.approx(3e-4, rel=1e-15)
    assert s.second_moment == s.I_z == pytest.approx(0.03 * 0.01**3 / 12, rel=1e-15)
    assert s.I_y == pytest.approx(0.01 * 0.03**3 / 12, rel=1e-15)
    assert s.polar == pytest.approx(s.I_y + s.I_z, rel=1e-15)


def test_tube_matches_pi_d4_over_64():
    s = am.tube(0.05, 0.04)
    assert s.area == pytest.approx(math.pi * (0.05**2 - 0.04**2) / 4, rel=1e-15)
    assert s.I_y == s.I_z == s.second_moment == pytest.approx(
        math.pi * (0.05**4 - 0.04**4) / 64, rel=1e-15)
    assert am.tube(0.02).second_moment == pytest.approx(math.pi * 0.02**4 / 64, rel=1e-15)


@pytest.mark.parametrize("call", [lambda: am.rectangle(0.0, 1.0), lambda: am.rectangle(1, -1),
                                  lambda: am.tube(0.01, 0.02), lambda: am.tube(0.01, 0.01),
                                  lambda: am.tube(0.01, -0.001)])
def test_bad_sections_are_value_errors(call):
    with pytest.raises(ValueError, match="d_in|d_out|b |h |must"):
        call()
