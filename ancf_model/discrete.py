"""Lumped one-degree-of-freedom parts: a mass on a spring and damper, a PD law.

:class:`Oscillator` integrates ``m x'' + c x' + k (x - x_r) = F`` over a
step of length ``h`` with the force ``F`` held constant (a zero-order hold,
what a co-simulation input is within a communication step) *exactly*: the
step is the matrix exponential of the augmented first-order system
``d/dt [x - x_r, v, F/m] = [[0, 1, 0], [-k/m, -c/m, 1], [0, 0, 0]] [...]``,
which covers every case (undamped, under-, critically and over-damped, free
mass ``k = 0``) with one formula and no step-size limit.

:func:`pd_force` is the proportional-derivative law
``F = k_p (x_s - x) + k_d (v_s - v)``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from .validation import positive, shown


def _finite(name: str, value, unit: str) -> float:
    """``value`` as a finite float [unit] (ValueError naming ``name``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite number [{unit}], got {shown(value)}")
    return float(value)


class Oscillator:
    """A mass ``m`` on a linear spring ``k`` and damper ``c`` to ground (1 DOF).

    Parameters
    ----------
    mass : float
        m [kg], > 0.
    stiffness : float
        k [N/m], >= 0 (default 0: no spring).
    damping : float
        c [N s/m], >= 0 (default 0).
    rest : float
        Spring rest position x_r [m] (default 0).
    """

    def __init__(self, mass: float, stiffness: float = 0.0, damping: float = 0.0,
                 rest: float = 0.0):
        self.mass = positive("mass", mass, "kg")
        self.stiffness = positive("stiffness", stiffness, "N/m", allow_zero=True)
        self.damping = positive("damping", damping, "N s/m", allow_zero=True)
        self.rest = _finite("rest", rest, "m")
        self._cache = (None, None)

    def _propagator(self, h: float) -> np.ndarray:
        """``expm(A h)`` of the augmented system (3, 3), cached for the last ``h``."""
        if self._cache[0] != h:
            m, k, c = self.mass, self.stiffness, self.damping
            a = np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, 1.0], [0.0, 0.0, 0.0]])
            self._cache = (h, expm(a * h))
        return self._cache[1]

    def step(self, x: float, v: float, force: float, h: float) -> tuple:
        """Position [m] and velocity [m/s] after ``h`` [s] under a constant ``force`` [N].

        ``h`` must be > 0; the result is exact up to round-off of the matrix
        exponential (relative ~1e-15 for ``h`` below a few periods).
        """
        h = positive("h", h, "s")
        e = self._propagator(h)
        z = e @ np.array([x - self.rest, v, force / self.mass])
        return float(z[0] + self.rest), float(z[1])

    def spring_force(self, x: float, v: float) -> float:
        """Force of the spring and damper on the mass, ``-k (x - x_r) - c v`` [N]."""
        return -self.stiffness * (x - self.rest) - self.damping * v

    def energy(self, x: float, v: float) -> float:
        """Kinetic plus spring energy ``m v^2 / 2 + k (x - x_r)^2 / 2`` [J]."""
        return 0.5 * self.mass * v * v + 0.5 * self.stiffness * (x - self.rest) ** 2


def pd_force(kp: float, kd: float, set_point: float, position: float,
             set_point_rate: float = 0.0, velocity: float = 0.0) -> float:
    """``k_p (x_s - x) + k_d (v_s - v)`` [N].

    Parameters
    ----------
    kp : float
        Proportional gain k_p [N/m], >= 0.
    kd : float
        Derivative gain k_d [N s/m], >= 0.
    set_point, position : float
        Set point x_s and measured position x [m].
    set_point_rate, velocity : float
        Their rates v_s, v [m/s] (default 0 each).

    Returns
    -------
    float
        The force [N] along the axis of x (positive towards larger x).
    """
    kp = positive("kp", kp, "N/m", allow_zero=True)
    kd = positive("kd", kd, "N s/m", allow_zero=True)
    return kp * (set_point - position) + kd * (set_point_rate - velocity)
