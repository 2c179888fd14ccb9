"""``ancf simulate``: run an FMI 2.0 co-simulation FMU with fmpy, strictly.

Unlike ``fmpy simulate`` (which records the last successful time and exits 0
when ``fmi2DoStep`` returns fmi2Discard), the run stops at the first
``fmi2DoStep`` that returns fmi2Discard, fmi2Error or fmi2Fatal, says at which
time and why (the FMU's log messages), still writes what was recorded up to
then, and exits 1.

The loop is fmpy's (``instantiate_fmu``, ``apply_start_values``, ``Input``,
``Recorder``, ``write_csv``) on a fixed communication grid
``t_k = t_start + k * step`` whose last step lands on the stop time.
"""
from __future__ import annotations

import contextlib
import io
import math
import shutil
import sys
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ancf_model import progress as progress_mod

STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
EXIT_OK, EXIT_FMU_FAILED, EXIT_USAGE = 0, 1, 2


@dataclass
class Run:
    """What a run produced: the recorded outputs, its end and the FMU's messages."""

    result: np.ndarray
    status: int = 0
    time: float = 0.0
    step: float = 0.0
    function: str = ""
    messages: list = field(default_factory=list)

    @property
    def failed(self) -> bool:
        """Whether an FMI call returned fmi2Discard, fmi2Error or fmi2Fatal."""
        return self.status >= 2

    def explain(self) -> str:
        """One paragraph: which call failed at which time, and the FMU's reasons."""
        what = (f"{self.function} from t = {self.time:.9g} s to {self.time + self.step:.9g} s"
                if self.function == "fmi2DoStep" else f"{self.function} at t = {self.time:.9g} s")
        reasons = [m for status, m in self.messages if status >= 2] or ["(no message)"]
        return (f"the FMU returned fmi2{STATUS[self.status]}: {what}; it said: "
                + " | ".join(reasons))


class Log:
    """The FMU's log callback: keeps every message and prints it to stderr.

    Messages of status Discard or worse are always printed; the others unless
    ``quiet``.
    """

    def __init__(self, quiet: bool, echo: bool = True):
        self.quiet = quiet
        self.echo = echo
        self.messages = []

    def __call__(self, component, instance, status, category, message) -> None:
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        self.messages.append((int(status), text))
        if self.echo and (status >= 2 or not self.quiet):
            say(f"[{STATUS[status] if status < len(STATUS) else status}] {text}")


def say(text: str) -> None:
    """Print to stderr without breaking a progress bar."""
    try:
        from tqdm import tqdm
    except ImportError:
        print(text, file=sys.stderr)
    else:
        tqdm.write(text, file=sys.stderr)


def grid(start: float, stop: float, step: float) -> np.ndarray:
    """Communication points ``start + k step``, the last one exactly ``stop``."""
    n = max(1, math.ceil((stop - start) / step * (1.0 - 1e-12)))
    return np.minimum(start + np.arange(n + 1) * step, stop)


def run(path, md, *, start=0.0, stop=1.0, step=1e-3, every=1, start_values=None,
        signals=None, output=None, debug=False, quiet=False, progress=False,
        unzipped=None, echo=True) -> Run:
    """Simulate the FMU at ``path`` (model description ``md``); never raises for FMU failure.

    Parameters
    ----------
    path : str
        The FMU.
    md : fmpy ModelDescription
    start, stop, step : float
        Start and stop time and communication step [s].
    every : int
        Record every ``every``-th communication point (and the last one).
    start_values : dict, optional
        Name -> value (already converted to the variable's type).
    signals : structured ndarray, optional
        Input signals (fmpy's ``Input`` format: ``time`` first).
    output : list of str, optional
        Variables to record (default: the outputs).
    debug : bool
        Instantiate with ``loggingOn``.
    quiet : bool
        Print only messages of status Discard or worse.
    progress : bool
        Show a progress bar of the communication steps.
    unzipped : str, optional
        An extraction of the FMU to use (and keep); default: extract ``path``
        into a temporary directory and remove it afterwards.
    echo : bool
        Print the log messages to stderr (False: only keep them in the result).

    Returns
    -------
    Run
    """
    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    from fmpy.simulation import Recorder, instantiate_fmu
    log, times = Log(quiet, echo), grid(start, stop, step)
    own = unzipped is None
    unzipped = extract(path) if own else unzipped
    fmu, recorder = None, None
    state = SimpleNamespace(function="fmi2Instantiate", time=start, step=0.0)
    try:
        fmu = instantiate_fmu(unzipped, md, "CoSimulation", debug_logging=debug, logger=log)
        state.function = "initialization"
        inputs = _initialize(fmu, md, start, stop, start_values or {}, signals)
        recorder = Recorder(fmu, md, variableNames=output)
        recorder.sample(start)
        status = _loop(fmu, inputs, recorder, times, every, state, progress)
    except FMICallException as exc:
        status = exc.status
    result = recorder.result() if recorder is not None else None
    _close(fmu, status)
    if own:
        shutil.rmtree(unzipped, ignore_errors=True)
    return Run(result, status, state.time, state.step, state.function, log.messages)


def _initialize(fmu, md, start, stop, values, signals):
    """Set up the experiment, start values and inputs as fmpy does; returns the ``Input``."""
    from fmpy.simulation import (Input, apply_start_values, settable_in_initialization_mode,
                                 settable_in_instantiated)
    fmu.setupExperiment(startTime=start, stopTime=stop)
    apply_start_values(fmu, md, values, settable=settable_in_instantiated)
    fmu.enterInitializationMode()
    apply_start_values(fmu, md, values, settable=settable_in_initialization_mode)
    with contextlib.redirect_stdout(io.StringIO()):  # fmpy prints a line per input not
        inputs = Input(fmu, md, signals)             # in the file: those keep their values
    inputs.apply(start)
    fmu.exitInitializationMode()
    return inputs


def _loop(fmu, inputs, recorder, times, every, state, progress) -> int:
    """The communication steps; returns the last status (0 on success)."""
    from fmpy.fmi1 import FMICallException
    n = times.size - 1
    with progress_mod.bar(progress, n, "simulate", "step") as shown:
        for k in range(n):
            state.function, state.time, state.step = "fmi2DoStep", times[k], times[k + 1] - times[k]
            inputs.apply(times[k], continuous=True, discrete=True, after_event=True)
            try:
                fmu.doStep(currentCommunicationPoint=times[k],
                           communicationStepSize=times[k + 1] - times[k])
            except FMICallException as exc:
                if k % every:  # keep the last state reached
                    recorder.sample(times[k])
                return exc.status
            if (k + 1) % every == 0 or k + 1 == n:
                recorder.sample(times[k + 1])
            shown.update()
    return 0


def _close(fmu, status: int) -> None:
    """Terminate and free as the FMI 2.0 state machine allows after ``status``."""
    if fmu is None or status >= 4:  # after fmi2Fatal no call is allowed
        return
    from fmpy.fmi1 import FMICallException
    try:
        if status <= 2:
            fmu.terminate()
    except FMICallException:
        pass  # the FMU already said why; freeing is still allowed
    fmu.freeInstance()


def trajectory(result, dim: int):
    """A plotting-ready view (``t``, ``positions``, ``tip``, ``energies``) of FMU outputs.

    Needs the outputs ``node[i].x`` ... and ``tip.x`` ...; the energies are
    those of ``energy.kinetic``, ``energy.strain``, ``energy.potential`` found.
    """
    names = result.dtype.names
    axes = "xyz"[:dim]
    n_nodes = sum(1 for name in names if name.startswith("node[") and name.endswith("].x"))
    if n_nodes == 0:
        raise ValueError("the recorded outputs have no node positions (node[i].x); "
                         "record them to plot or animate")
    positions = np.stack([np.stack([result[f"node[{i}].{a}"] for a in axes], axis=-1)
                          for i in range(1, n_nodes + 1)], axis=1)
    tip = np.stack([result[f"tip.{a}"] for a in axes], axis=-1) if "tip.x" in names \
        else positions[:, -1]
    energies = {key: np.asarray(result[f"energy.{key}"]) for key in
                ("kinetic", "strain", "potential") if f"energy.{key}" in names}
    return SimpleNamespace(t=np.asarray(result["time"]), positions=positions, tip=tip,
                           energies=energies)
