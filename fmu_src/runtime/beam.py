"""Library side of the FMU: FMI parameter values -> ``ancf_model`` calls.

No physics here: the model is ``ancf_model.straight_beam``, the time stepper
``ancf_model.GeneralizedAlpha``; this module only translates names, checks ranges,
keeps the flat input/output vectors of :mod:`.layout` and makes failed steps side-effect
free.  The library module is passed in (``am``) so that the FMU can use its bundled copy
and tests the repository's.
"""
from __future__ import annotations

import importlib
import math
import pkgutil
from types import ModuleType
import numpy as np

from . import layout


def import_library(package: str) -> ModuleType:
    """Import ``<package>.ancf_model`` and all of its submodules.

    Importing everything up front means nothing is read from the FMU's (temporary)
    resources directory later, e.g. after the host deleted it.

    Parameters
    ----------
    package : str
        Name of the bundle package that contains ``ancf_model``.
    """
    am = importlib.import_module(f"{package}.ancf_model")
    for info in pkgutil.walk_packages(am.__path__, prefix=f"{am.__name__}."):
        importlib.import_module(info.name)
    return am


def _range_text(spec: dict) -> str:
    low, high = spec["min"], spec["max"]
    if low == 5e-324:
        low_text = "> 0"
    elif low is not None:
        low_text = f">= {low:g}"
    else:
        low_text = ""
    high_text = f"<= {high:g}" if high is not None else ""
    joined = " and ".join(t for t in (low_text, high_text) if t)
    return f"a finite number {joined}".strip() if spec["type"] == "Real" else \
        f"an integer {joined}"


def check_parameters(specs: list, values: dict) -> list:
    """Messages for every parameter outside its range (empty list: all valid).

    Parameters
    ----------
    specs : list of dict
        Variable records (``fmu_src.variables.Variable.to_json``) of the parameters.
    values : dict
        Parameter name -> value.
    """
    problems = []
    for spec in specs:
        name, value = spec["name"], values[spec["name"]]
        low = -math.inf if spec["min"] is None else spec["min"]
        high = math.inf if spec["max"] is None else spec["max"]
        if not (math.isfinite(value) and low <= value <= high):
            unit = f" {spec['unit']}" if spec.get("unit") not in (None, "1") else ""
            problems.append(f"parameter {name} = {value!r}{unit} is invalid: it must be "
                            f"{_range_text(spec)}")
    directions = [n for n in values if n.startswith("direction_")]
    if directions and all(values[n] == 0.0 for n in directions):
        problems.append(f"parameters {', '.join(directions)} are all 0: the beam direction "
                        "must be a non-zero vector")
    return problems


def _vector(values: dict, prefix: str, dim: int) -> tuple:
    return tuple(float(values[f"{prefix}_{a}"]) for a in layout.AXES[:dim])


class BeamRuntime:
    """One beam and its time stepper, driven through flat input/output vectors.

    Parameters
    ----------
    am : module
        The ``ancf_model`` package to use.
    element : str
        ``"beam2d"`` or ``"beam3d"``.
    n_elements : int
        Number of elements.
    parameters : dict
        FMI parameter name -> value (already checked with :func:`check_parameters`).
    inputs : sequence of float
        Initial nodal forces ``u`` [N] (see :mod:`.layout`).
    start_time : float
        Initial time [s].
    """

    def __init__(self, am: ModuleType, element: str, n_elements: int, parameters: dict,
                 inputs, start_time: float = 0.0):
        self.parameters = dict(parameters)
        self.dim = 2 if element == "beam2d" else 3
        self.n_nodes = n_elements + 1
        p = self.parameters
        if self.dim == 2:
            direction = (math.cos(p["angle"]), math.sin(p["angle"]))
        else:
            direction = _vector(p, "direction", 3)
        model = am.straight_beam(
            element, length=p["length"], n_elements=n_elements,
            youngs_modulus=p["youngs_modulus"], density=p["density"], area=p["area"],
            second_moment=p["second_moment"], root=layout.SUPPORTS[int(p["support"])],
            origin=_vector(p, "root", self.dim), direction=direction,
            damping=p["damping"])
        self._applied = np.array(inputs, dtype=float)
        forces = self._applied.reshape(self.n_nodes, self.dim) if self._applied.any() \
            else None
        self.integrator = am.GeneralizedAlpha(
            model, h_max=p["max_internal_step"], rho_inf=p["rho_inf"],
            gravity=_vector(p, "gravity", self.dim), forces=forces, t0=float(start_time))
        self._y = self._empty()

    def _empty(self) -> list:
        return [None] * layout.output_size(self.dim, self.n_nodes)

    @property
    def time(self) -> float:
        """Current time [s]."""
        return float(self.integrator.t)

    def advance(self, t_end: float, inputs) -> tuple:
        """Integrate to ``t_end`` with the nodal forces ``inputs`` held constant.

        Returns
        -------
        ok : bool
            False if the step failed; the state is then exactly as before the call.
        message : str
            The integrator's message.
        """
        forces = np.array(inputs, dtype=float)
        previous = self._applied
        changed = not np.array_equal(forces, previous)
        if changed:
            self.integrator.set_forces(forces.reshape(self.n_nodes, self.dim))
            self._applied = forces
        ok = bool(self.integrator.step_to(t_end))
        if ok:
            self._y = self._empty()
        elif changed:
            self.integrator.set_forces(previous.reshape(self.n_nodes, self.dim))
            self._applied = previous
        return ok, str(self.integrator.message)

    def output(self, index: int) -> float:
        """Entry ``index`` of the output vector ``y`` of :mod:`.layout`.

        Computed per group (positions, tip velocity, reaction, energies) on first access
        after a step, so a master that reads only positions pays for nothing else.
        """
        value = self._y[index]
        if value is None:
            self._fill(index)
            value = self._y[index]
        return value

    def _fill(self, index: int) -> None:
        dim, n, integ = self.dim, self.n_nodes, self.integrator
        velocity = layout.tip_velocity(dim, n)
        reaction = layout.root_force(dim, n)
        energy = layout.energy(dim, n)
        if index < velocity:
            start, values = 0, integ.positions().ravel()
        elif index < reaction:
            start, values = velocity, integ.velocities()[-1]
        elif index < energy:
            start, values = reaction, integ.reaction()[0]
        else:
            energies = integ.energies()
            start, values = energy, [energies[k] for k in layout.ENERGIES]
        self._y[start:start + len(values)] = [float(v) for v in values]

    def get_state(self) -> tuple:
        """``(integrator state, applied forces)`` as private copies."""
        state = {k: (v.copy() if isinstance(v, np.ndarray) else v)
                 for k, v in self.integrator.get_state().items()}
        return state, self._applied.tolist()

    def set_state(self, state: dict, applied) -> None:
        """Restore what :meth:`get_state` returned (``ValueError`` if malformed)."""
        forces = np.array(applied, dtype=float)
        if forces.shape != (self.n_nodes * self.dim,):
            raise ValueError(f"applied forces must have {self.n_nodes * self.dim} entries, "
                             f"got {forces.shape}")
        self.integrator.set_state(
            {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in state.items()})
        self._applied = forces
        self._y = self._empty()
