"""Library side of the FMU: FMI parameter values -> ``ancf_model`` calls.

No physics here: the model is what the build configuration's builder returns
(:mod:`.models`), the time stepper ``ancf_model.GeneralizedAlpha``; this module only
translates names, checks ranges,
keeps the flat input/output vectors of :mod:`.layout`, sets a carried root's hold from its
inputs, and makes failed steps side-effect free.  The library module is passed in (``am``) so that the FMU can use its bundled copy
and tests the repository's.
"""
from __future__ import annotations

import copy
import math
from types import ModuleType
from typing import Optional

import numpy as np

from . import codec, layout, models


def sizes(model) -> dict:
    """What bounds a state of ``model``: ``dim``, ``n_nodes``, ``n_dof`` (plain ints)."""
    return {"dim": int(model.dim), "n_nodes": int(model.n_nodes), "n_dof": int(model.n_dof)}


def max_state_bytes(size: dict, parameter_names) -> int:
    """Largest serialized state (:mod:`.codec`) an FMU of this size can produce [bytes].

    Counts every number a state holds, each at its longest text form (a few kB for a
    beam), so a larger blob is refused before it is decoded.

    Parameters
    ----------
    size : dict
        :func:`sizes` of the FMU's model.
    parameter_names : iterable of str
        The FMU's parameters.
    """
    names = list(parameter_names)
    dim, n_nodes, n_dof = size["dim"], size["n_nodes"], size["n_dof"]
    torque = 1 if dim == 2 else 3
    numbers = (4 * n_dof  # q, v, a, factor_q
               + n_nodes * (2 * dim + torque)  # forces, torques (integrator); inputs
               + dim + 2 * (layout.drive_size(dim) + dim) + 1  # tip, root inputs; the hold
               + 2 + 4 * dim  # pressure (input, integrator), a plate's 4 edge loads
               + len(names)  # parameter values
               + 26)  # scalars, counters, array shapes, version, n_elements (20 in all)
    return codec.max_bytes(numbers, names)


def _inputs(values, size: int, what: str) -> np.ndarray:
    """The input vector ``u`` (:mod:`.layout`) as ``size`` finite floats."""
    try:
        u = np.array(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{what} must be {size} numbers") from None
    if u.shape != (size,) or not np.all(np.isfinite(u)):
        raise ValueError(f"{what} must be {size} finite numbers, got shape {u.shape}")
    return u


class BeamRuntime:
    """One model and its time stepper, driven through flat input/output vectors.

    The integrator state lives in one place: the integrator, or - after a restore into
    a runtime that had none - the state data and their checked (parsed) values, from
    which the integrator is made when a step or an output first needs it
    (:attr:`integrator`).

    Parameters
    ----------
    am : module
        The ``ancf_model`` package to use.
    config : dict
        Build configuration of the model (:func:`.models.build`).
    parameters : dict
        FMI parameter name -> value (already checked with :func:`.checks.check_parameters`).
    inputs : sequence of float, optional
        Initial inputs ``u`` (see :mod:`.layout`): nodal and tip forces [N] and, for a
        carried build, the root hold; the integrator starts at once, at the model's
        reference configuration (the root where the hold puts it).
    start_time : float
        Initial time [s].
    state : dict, optional
        Instead of ``inputs``: an integrator state (:meth:`get_state`) to continue from,
        checked as by :meth:`set_state`; no integrator is made yet.
    hold : list of float, optional
        With ``state``, for a carried build: the root hold (:meth:`hold_state`).

    Attributes
    ----------
    hold : ancf_model.FirstOrderHold or None
        The root's first-order hold of a carried build, owned here: the model's
        ``Prescribed`` root reads it; :meth:`advance` sets it from the root inputs.
    """

    def __init__(self, am: ModuleType, config: dict, parameters: dict, inputs=None,
                 start_time: float = 0.0, state: Optional[dict] = None, hold=None):
        self.parameters = dict(parameters)
        self._am = am
        self.max_steps = int(self.parameters["max_internal_steps"])
        self._integrator = None
        self._pending = None  # (state data, parse_state of them) while no integrator
        self._held = None  # (integrator, input bytes) whose loads it holds: see advance
        self.hold = self._computed(models.hold, am, config, self.parameters)
        self.model = self._computed(models.build, am, config, self.parameters, self.hold)
        self.dim, self.n_nodes = int(self.model.dim), int(self.model.n_nodes)
        self._config, self._surface = config, models.surface(config)
        self.n_inputs = layout.input_size(self.dim, self.n_nodes, self.hold is not None,
                                          self._surface)
        self._n_outputs = layout.output_size(self.dim, self.n_nodes)
        self._y = self._empty()
        if state is None:
            u = _inputs(inputs, self.n_inputs, "the initial inputs")
            self._set_hold(float(start_time), u)
            self._integrator = self._computed(self._new_integrator, self._loads(u),
                                              float(start_time))
        else:
            self.set_state(state, start_time, hold)

    @staticmethod
    def _computed(function, *args):
        """``function(*args)``; valid but absurd parameter values are a ValueError."""
        try:
            return function(*args)
        except (ArithmeticError, np.linalg.LinAlgError) as exc:
            raise ValueError(f"the parameters give a model that cannot be computed "
                             f"({exc}): are their magnitudes physical?") from None

    def _new_integrator(self, loads: dict, t0: float):
        """The time stepper of the model under ``loads`` (:meth:`_loads`), at rest at
        ``t0``."""
        p = self.parameters
        forces = loads["forces"] if loads["forces"].any() else None
        return self._am.GeneralizedAlpha(
            self.model, h_max=p["max_internal_step"], rho_inf=p["rho_inf"],
            gravity=models.vector(p, "gravity", self.dim), forces=forces, t0=t0,
            pressure=loads["pressure"] or None, edge_loads=loads["edge_loads"] or None)

    def _loads(self, u: np.ndarray) -> dict:
        """The loads of the inputs (``GeneralizedAlpha.set_loads`` keywords): ``node[i].F_*``
        [N], ``tip.F_*`` [N] (on a beam's tip node, along a plate's right edge) and a
        plate's ``pressure`` [Pa] (:func:`.models.loads`)."""
        dim, n = self.dim, self.n_nodes
        start = layout.tip_force(dim, n)
        tip = (u[start:start + dim], None if self._surface else self.model.tip_node)
        pressure = u[layout.pressure(dim, n, self.hold is not None)] if self._surface \
            else 0.0
        return models.loads(self._config, self.parameters, u[:n * dim].reshape(n, dim),
                            tip, pressure)

    def _set_hold(self, t0: float, u: np.ndarray) -> None:
        """Start the root's hold at ``t0`` [s] from the root inputs of ``u`` (carried
        builds; ValueError, hold unchanged, for a zero 3D direction)."""
        if self.hold is None:
            return
        dim = self.dim
        k, j = layout.root_drive(dim, self.n_nodes), layout.root_acceleration(dim, self.n_nodes)
        x, v, rest, a = u[k:k + dim], u[k + dim:k + 2 * dim], u[k + 2 * dim:j], u[j:j + dim]
        if not self.hold.clamped:
            self.hold.set(t0, x, v, acceleration=a)
        elif dim == 2:  # the FMI angle [rad] as the library's direction vector
            self.hold.set(t0, x, v, (math.cos(rest[0]), math.sin(rest[0])), rest[1:],
                          acceleration=a)
        else:
            self.hold.set(t0, x, v, rest[:3], rest[3:], acceleration=a)

    def hold_state(self):
        """The root hold as plain floats (``FirstOrderHold.get_state``), or None."""
        return None if self.hold is None else self.hold.get_state()

    @property
    def integrator(self):
        """The ``GeneralizedAlpha`` stepper, made from a restored state on first use
        (``GeneralizedAlpha.from_parsed`` of the values :meth:`set_state` checked: no
        initial accelerations are solved, the state is not parsed again)."""
        if self._integrator is None:
            gravity = models.vector(self.parameters, "gravity", self.dim)
            parsed = self._pending[1]
            self._integrator = self._computed(
                lambda: self._am.GeneralizedAlpha.from_parsed(self.model, parsed,
                                                              gravity=gravity))
            self._pending = None
        return self._integrator

    def time_loop(self) -> str:
        """Which time loop the stepper runs, for the log: ``"numba"`` or ``"numpy (why)"``."""
        integ = self.integrator
        return integ.path + (f" ({integ.jit_reason})" if integ.jit_reason else "")

    def _empty(self) -> list:
        return [None] * self._n_outputs

    @property
    def time(self) -> float:
        """Current time [s]."""
        if self._integrator is None:
            return float(self._pending[1]["t"])
        return float(self._integrator.t)

    def advance(self, t_end: float, inputs) -> tuple:
        """Integrate to ``t_end`` with the inputs ``u`` held (:mod:`.layout`).

        The forces are held constant; a carried root's hold starts at the current time
        from the root inputs (position, velocity, acceleration; direction and angular
        velocity).

        Returns
        -------
        ok : bool
            False if the step failed; the state is then exactly as before the call.
        message : str
            The integrator's message.
        """
        integ = self.integrator
        u = np.array(inputs, dtype=float)
        held = self.hold_state()
        try:
            self._set_hold(self.time, u)
        except ValueError as exc:  # e.g. a zero direction
            return False, f"root inputs refused: {exc}"
        ok, message = self._advance_loads(integ, t_end, u)
        if not ok and held is not None:
            self.hold.set_state(held)
        return ok, message

    def _advance_loads(self, integ, t_end: float, u: np.ndarray) -> tuple:
        """``step_to(t_end)`` under the loads of the inputs ``u``; unchanged on failure.

        The loads are set only when ``u`` differs (bit for bit) from the inputs whose
        loads ``integ`` holds (a master holding its inputs pays for no new loads):
        holding loads equal to the held ones changes nothing (the step averages the loads
        of its start and end, the same values then), so the results are the same.
        """
        key = u.tobytes()
        same = self._held is not None and self._held[0] is integ and self._held[1] == key
        if not same:
            previous = integ.loading.held  # what the integrator holds (replaced, not changed)
            integ.set_loads(**self._loads(u))
        self._held = None
        ok = bool(integ.step_to(t_end, max_steps=self.max_steps))
        if ok:
            self._y = self._empty()
            self._held = (integ, key)
        elif not same:
            edges = self._am.plate_loads.edges(self.model)
            integ.set_loads(forces=previous.forces, pressure=float(previous.pressure),
                            edge_loads=dict(zip(edges, previous.edge_loads)))
        return ok, str(integ.message)

    def output(self, index: int, inputs=None) -> float:
        """Entry ``index`` of the output vector ``y`` of :mod:`.layout` (no output
        depends on the current ``inputs``: they act through the next step).

        Computed per group (positions, tip velocity, reaction, energies) on first access
        after a step, so a master that reads only positions pays for nothing else.
        """
        value = self._y[index]
        if value is None:
            self._fill(index)
            value = self._y[index]
        return value

    def _fill(self, index: int) -> None:
        dim, n, integ, model = self.dim, self.n_nodes, self.integrator, self.model
        velocity = layout.tip_velocity(dim, n)
        reaction = layout.root_force(dim, n)
        energy, tip = layout.energy(dim, n), layout.tip_position(dim, n)
        if index < velocity:
            start, values = 0, integ.positions().ravel()
        elif index < reaction:
            start, values = velocity, model.tip_point(integ.state.v)
        elif index < energy:  # force (all supports) and moment of the support on the body
            forces, moments = integ.reaction(moments=True)
            start = reaction
            values = np.concatenate((forces.sum(axis=0),
                                     np.atleast_1d(moments[model.root_node])))
        elif index < tip:
            energies = integ.energies()
            start, values = energy, [energies[k] for k in layout.ENERGIES]
        else:
            start, values = tip, model.tip_point(integ.state.q)
        self._y[start:start + len(values)] = [float(v) for v in values]

    def get_state(self) -> dict:
        """The integrator state (``GeneralizedAlpha.get_state``) as a private copy (the
        library's is one already: its arrays are copies, ``export_state``)."""
        if self._integrator is not None:
            return self._integrator.get_state()
        return _copied(self._pending[0])

    def check_step(self, t_end: float, step_size: float) -> Optional[str]:
        """Why a communication step to ``t_end`` is refused before integrating, or None.

        Refused: more internal steps than the parameter ``max_internal_steps``, or
        internal steps shorter than the library's shortest meaningful step.

        Parameters
        ----------
        t_end : float
            End of the step [s].
        step_size : float
            The master's communication step size [s] (named in the message).
        """
        timegrid = self._am.solvers.timegrid
        t_now, h_max = self.time, self.parameters["max_internal_step"]
        n, h_min, _ = timegrid.plan(t_now, t_end, h_max)
        if n > self.max_steps:
            return (f"communicationStepSize = {step_size!r} s needs {n} internal steps of "
                    f"at most max_internal_step = {h_max!r} s, more than "
                    f"max_internal_steps = {self.max_steps}; use a shorter communication "
                    "step (or raise max_internal_steps)")
        if not (t_end - t_now) / n >= h_min:
            return (f"communicationStepSize = {step_size!r} s at t = {t_now!r} s is shorter "
                    f"than the shortest internal step {h_min:.3g} s "
                    f"({timegrid.MIN_STEP_RATIO:g} of max(max_internal_step, |t|))")
        return None

    def check_state(self, state: dict, start_time: Optional[float] = None,
                    hold=None) -> None:
        """The checks of :meth:`set_state` without setting anything (``ValueError``).

        As many as a new runtime holding the state makes: the iteration matrix of the
        state is not factored (the integrator is made later).
        """
        self._parsed(state, start_time, hold)
        if hold is not None:  # its checks on a copy: set_state replaces, never mutates,
            copy.copy(self.hold).set_state(hold)  # the arrays, so this hold is untouched

    def set_state(self, state: dict, start_time: Optional[float] = None,
                  hold=None) -> None:
        """Restore what :meth:`get_state` (and :meth:`hold_state`) returned.

        Beyond the library's checks the state must fit this runtime: ``h_max`` and
        ``rho_inf`` equal to the parameters ``max_internal_step`` and ``rho_inf``, no
        torques, ``t >= start_time``, a ``hold`` exactly for a carried build.  Nothing
        changes when the state is refused (``ValueError``).  The state is parsed and
        checked once (``checkpoint.parse_state``); a runtime with an integrator imports
        the parsed values (``GeneralizedAlpha.import_state``, what its ``set_state``
        does after the same parse), one without keeps them for :attr:`integrator`.
        """
        parsed = self._parsed(state, start_time, hold)
        held, self._held = self.hold_state(), None  # the state's loads replace the held
        if hold is not None:
            self.hold.set_state(hold)  # checked first, all or nothing
        try:
            if self._integrator is None:
                self._pending = (_copied(state), parsed)
            else:
                self._integrator.import_state(parsed)
        except ValueError:
            if held is not None:
                self.hold.set_state(held)
            raise
        self._y = self._empty()

    def _parsed(self, state, start_time, hold) -> dict:
        """``checkpoint.parse_state`` of ``state`` after and before the checks of its fit
        to this runtime (ValueError); the root hold's own values are not checked."""
        self._check_settings(state)
        parsed = self._am.solvers.checkpoint.parse_state(self.model, state)
        self._check_fits(parsed, start_time)
        if (hold is None) != (self.hold is None):
            raise ValueError("the state's root hold does not fit this FMU (a hold exactly "
                             "for a carried build)")
        return parsed

    def _check_settings(self, state) -> None:
        """The integrator settings must be the parameters (checked first: they bound the
        other fields)."""
        if not isinstance(state, dict):
            return  # refused by the library's parse_state
        for field, name in (("h_max", "max_internal_step"), ("rho_inf", "rho_inf")):
            value = state.get(field)
            if field in state and not (type(value) is float
                                       and value == self.parameters[name]):
                raise ValueError(f"integrator field {field} = {value!r} must equal the "
                                 f"state's parameter {name} = {self.parameters[name]!r}")

    def _check_fits(self, d: dict, start_time) -> None:
        if d["torques"].any():
            raise ValueError("integrator field torques must be 0 (this FMU has no torque "
                             "inputs)")
        if start_time is not None and not d["t"] >= start_time:
            raise ValueError(f"integrator field t = {d['t']!r} s must be >= the state's "
                             f"start time {start_time!r} s")


def _copied(state: dict) -> dict:
    """``state`` with its arrays copied."""
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in state.items()}


#: the class the slave instantiates (every runtime module names one)
Runtime = BeamRuntime
