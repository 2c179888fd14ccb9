"""The small mutable state of a simulation."""
from dataclasses import dataclass

import numpy as np


@dataclass
class State:
    """Time and full coordinates, velocities, accelerations.

    Attributes
    ----------
    t : float
        Time [s].
    q, v, a : ndarray, shape (n_dof,)
        Coordinates [m, 1], their rates [m/s, 1/s] and accelerations
        [m/s^2, 1/s^2] (positions, slope vectors).
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def copy(self) -> "State":
        """A deep copy."""
        return State(float(self.t), self.q.copy(), self.v.copy(), self.a.copy())
