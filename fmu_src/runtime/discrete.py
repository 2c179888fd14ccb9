"""Runtime of the companion FMUs (``MassSpringDamper``, ``Cart``, ``PDController``).

No physics here: a mass on a spring and damper is ``ancf_model.Oscillator`` (its exact step
under a force held over the communication step), a PD law ``ancf_model.pd_force``.  This
module maps the flat input vector ``u`` and the FMI parameters onto those calls, keeps
``t, x, v`` and ``a``, the mean acceleration over the last step (at the start: the
acceleration under the initial inputs), as the state (plain floats) and names the outputs.  The same interface as
:class:`.beam.BeamRuntime`, so the slave and the state machinery need not know which FMU
they run.

Build configuration (``"model"`` in ``ancf_fmu.json``, from ``fmu_src/companions.py``)::

    {"builder": "oscillator", "force": [[input index, sign], ...], "outputs": [key, ...]}
    {"builder": "pd", "outputs": ["force"]}

The force on the mass is ``sum(sign * u[index])``; output ``j`` is the quantity
``outputs[j]`` of :data:`OUTPUTS`.
"""
from __future__ import annotations

import math
from types import ModuleType
from typing import Optional

from . import codec

FORMAT = "ancf-fmu.discrete/2"
_FIELDS = ("t", "x", "v", "a")
#: output keys: x [m], v [m/s], spring force on the mass [N], rail height [m], 0, PD force,
#: mean acceleration over the last step [m/s^2]
OUTPUTS = ("x", "v", "spring", "rail_y", "zero", "force", "a")
BUILDERS = ("oscillator", "pd")


def max_state_bytes(size: dict, parameter_names) -> int:
    """Largest serialized state of a companion FMU [bytes] (``size["n_inputs"]``)."""
    names = list(parameter_names)
    return codec.max_bytes(size["n_inputs"] + len(names) + len(_FIELDS) + 8, names)


class DiscreteRuntime:
    """A companion part and its state ``t, x, v``, driven through flat vectors.

    Parameters
    ----------
    am : module
        The ``ancf_model`` package.
    config : dict
        Build configuration (module docstring).
    parameters : dict
        FMI parameters (checked): ``mass`` [kg], ``stiffness`` [N/m], ``damping``
        [N s/m], ``rest`` [m], ``x0`` [m], ``v0`` [m/s] (oscillators), ``rail_y`` [m]
        (cart), ``kp`` [N/m], ``kd`` [N s/m] (PD).
    inputs : sequence of float, optional
        Initial inputs: the initial acceleration is that under their force (none: 0).
    start_time : float
        Initial time [s].
    state : dict, optional
        A state of :meth:`get_state` to continue from (checked).
    hold : None
        Companions have no root hold (anything else is refused).
    """

    def __init__(self, am: ModuleType, config: dict, parameters: dict, inputs=None,
                 start_time: float = 0.0, state: Optional[dict] = None, hold=None):
        if config.get("builder") not in BUILDERS:
            raise ValueError(f"companion builder must be one of {BUILDERS}, got "
                             f"{config.get('builder')!r}")
        self.parameters, self._am, self._config = dict(parameters), am, config
        p = self.parameters
        self.part = None
        if config["builder"] == "oscillator":
            self.part = am.Oscillator(p["mass"], p["stiffness"], p["damping"], p["rest"])
        self._t, self._x, self._v = float(start_time), p.get("x0", 0.0), p.get("v0", 0.0)
        self._a = 0.0
        if self.part is not None and inputs is not None:
            force = self.force(inputs) + self.part.spring_force(self._x, self._v)
            self._a = force / self.part.mass
        if state is not None:
            self.set_state(state, start_time, hold)

    @property
    def time(self) -> float:
        """Current time [s]."""
        return self._t

    def hold_state(self):
        """None: a companion has no root hold."""
        return None

    def check_step(self, t_end: float, step_size: float) -> Optional[str]:
        """None: the step is exact for any length (no internal steps)."""
        return None

    def force(self, inputs) -> float:
        """The force on the mass of the inputs [N]."""
        return math.fsum(sign * float(inputs[k]) for k, sign in self._config["force"])

    def advance(self, t_end: float, inputs) -> tuple:
        """Step to ``t_end`` with the inputs held; ``(ok, message)``, unchanged if not ok."""
        if self.part is None:  # a PD law has no dynamics
            self._t = float(t_end)
            return True, ""
        h = t_end - self._t
        try:
            x, v = self.part.step(self._x, self._v, self.force(inputs), h)
        except (ValueError, ArithmeticError) as exc:
            return False, str(exc)
        a = (v - self._v) / h
        if not (math.isfinite(x) and math.isfinite(v) and math.isfinite(a)):
            return False, f"the state is not finite after the step to t = {t_end!r} s"
        self._t, self._x, self._v, self._a = float(t_end), x, v, a
        return True, ""

    def output(self, index: int, inputs=None) -> float:
        """Output ``index`` (the configuration's ``outputs``) now; the PD force from the
        current ``inputs`` (direct feed-through)."""
        key = self._config["outputs"][index]
        p = self.parameters
        if key == "force":
            u = inputs
            return float(self._am.pd_force(p["kp"], p["kd"], u[0], u[1], u[2], u[3]))
        if key == "spring":
            return float(self.part.spring_force(self._x, self._v))
        return float({"x": self._x, "v": self._v, "a": self._a,
                      "rail_y": p.get("rail_y", 0.0), "zero": 0.0}[key])

    def get_state(self) -> dict:
        """``{"format", "t", "x", "v", "a"}`` (plain floats)."""
        return {"format": FORMAT, "t": self._t, "x": self._x, "v": self._v, "a": self._a}

    def check_state(self, state: dict, start_time: Optional[float] = None,
                    hold=None) -> None:
        """The checks of :meth:`set_state` without setting anything (``ValueError``)."""
        if hold is not None:
            raise ValueError("the state has a root hold; this FMU has none")
        if not isinstance(state, dict) or set(state) != {"format", *_FIELDS} \
                or state["format"] != FORMAT:
            raise ValueError(f"the integrator state must be {{'format': {FORMAT!r}, 't', "
                             "'x', 'v', 'a'}")
        for key in _FIELDS:
            if type(state[key]) is not float or not math.isfinite(state[key]):
                raise ValueError(f"integrator field {key} = {state[key]!r} must be a finite "
                                 "number")
        if start_time is not None and not state["t"] >= start_time:
            raise ValueError(f"integrator field t = {state['t']!r} s must be >= the state's "
                             f"start time {start_time!r} s")

    def set_state(self, state: dict, start_time: Optional[float] = None,
                  hold=None) -> None:
        """Restore :meth:`get_state` (ValueError naming the field; nothing changed)."""
        self.check_state(state, start_time, hold)
        self._t, self._x, self._v, self._a = state["t"], state["x"], state["v"], state["a"]


#: the class the slave instantiates (every runtime module names one)
Runtime = DiscreteRuntime
