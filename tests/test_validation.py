"""The shared argument validators (ancf_model.validation)."""
import numpy as np
import pytest

from ancf_model import validation as va


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, np.inf, "x", None, True])
def test_positive_refuses_and_names_unit_and_value(value):
    with pytest.raises(ValueError, match=r"^length must be .*\[m\], got"):
        va.positive("length", value, "m")


def test_positive_allow_zero_and_conversion():
    assert va.positive("damping", 0, "s", allow_zero=True) == 0.0
    assert va.positive("dt", np.float32(0.5), "s") == 0.5
    with pytest.raises(ValueError, match=r"damping must be finite and >= 0 \[s\], got -1"):
        va.positive("damping", -1, "s", allow_zero=True)


@pytest.mark.parametrize("value, low, high, label, text", [
    (0, 1, None, None, "n must be an integer >= 1, got 0"),
    (2.0, 1, None, None, "n must be an integer >= 1, got 2.0"),
    (True, 0, None, None, "n must be an integer >= 0, got True"),
    (9, 1, 8, None, r"n must be an integer in \[1, 8\], got 9"),
    (-1, 0, 2**63 - 1, "2**63 - 1", r"n must be an integer in \[0, 2\*\*63 - 1\], got -1"),
])
def test_count_messages(value, low, high, label, text):
    with pytest.raises(ValueError, match=f"^{text}$"):
        va.count("n", value, low, high, label)


def test_count_accepts_numpy_integers():
    assert va.count("n", np.int64(3), 1) == 3 and type(va.count("n", np.int64(3), 1)) is int


def test_vector_and_finite_array():
    assert np.array_equal(va.vector("g", (0, -9.81), 2), [0.0, -9.81])
    with pytest.raises(ValueError, match="g must be 2 finite numbers"):
        va.vector("g", (0, 1, 2), 2)
    with pytest.raises(ValueError, match="direction must be a non-zero vector"):
        va.vector("direction", (0, 0), 2, nonzero=True)
    with pytest.raises(ValueError, match=r"q0 must be a finite array of shape \(3,\), got shape \(2,\)"):
        va.finite_array("q0", [1.0, 2.0], 3)
    with pytest.raises(ValueError, match=r"q0 must be a finite array of shape \(3,\)"):
        va.finite_array("q0", ["a", "b", "c"], 3)


def test_long_values_are_shortened_in_messages():
    with pytest.raises(ValueError) as err:
        va.count("n", "x" * 1000, 1)
    assert len(str(err.value)) < 150 and str(err.value).endswith("...")
