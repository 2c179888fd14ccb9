"""Parameter studies of an FMU on dask (``pip install "ancf-fmu[sweep]"``).

:func:`run_sweep` runs one FMU simulation per row of a :class:`Design` (a
full grid, :func:`grid`, or a Latin-hypercube sample, :func:`latin_hypercube`)
as dask ``distributed`` tasks and collects the outputs at the stop time in a
:class:`SweepResult` (CSV, Parquet with pyarrow, a plot by
:func:`fmu_src.sweep.plot.plot_sweep`).  Without a scheduler it starts a
``LocalCluster`` of single-threaded worker processes; with one
(``"tcp://host:8786"``, or a ``distributed.Client``) it runs on that cluster,
whose workers need ``ancf-fmu`` installed (the FMU's own requirements, numpy
and scipy, come with it).

The FMU is sent once to every worker (``Client.scatter(..., broadcast=True)``)
and extracted once per worker (:class:`~fmu_src.sweep.worker.FmuCache`).  A
run that fails (fmi2Discard, fmi2Error, fmi2Fatal) is a row with
``success = False`` and the FMU's reason in ``message``, not an exception.
"""
from __future__ import annotations

import hashlib
from contextlib import contextmanager
from pathlib import Path

from .design import Design, grid, latin_hypercube
from .table import SweepResult

__all__ = ["Design", "SweepResult", "default_outputs", "grid", "latin_hypercube",
           "run_sweep"]


def _require_distributed():
    """Import ``distributed``; an ImportError naming the extra if it is missing."""
    try:
        import distributed
    except ImportError as exc:
        raise ImportError("sweeps need dask.distributed: pip install \"ancf-fmu[sweep]\" "
                          "(or pip install \"dask[distributed]\")") from exc
    return distributed


@contextmanager
def connect(scheduler=None, n_workers=None, timeout: float = 10.0):
    """A ``distributed.Client``: of a new LocalCluster, of an address, or the one given.

    Parameters
    ----------
    scheduler : str or distributed.Client, optional
        None: start a ``LocalCluster`` (``n_workers`` processes of one thread;
        closed on exit).  A str: the scheduler's address, e.g.
        ``"tcp://10.0.0.5:8786"`` (the client is closed on exit, the cluster
        not).  A Client: used as it is.
    n_workers : int, optional
        Workers of the LocalCluster (default: dask's, one per core).
    timeout : float
        Seconds to wait for the scheduler at an address.

    Raises
    ------
    OSError
        The scheduler at the address cannot be reached within ``timeout``.
    """
    distributed = _require_distributed()
    if isinstance(scheduler, distributed.Client):
        yield scheduler
        return
    if scheduler is not None:
        with distributed.Client(str(scheduler), timeout=f"{float(timeout)}s") as client:
            yield client
        return
    with distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1,
                                  processes=True, dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        yield client


def _settings(md, start_time, stop_time, step, outputs) -> dict:
    """Times [s] (the FMU's default experiment where not given) and the outputs."""
    exp = md.defaultExperiment

    def default(value, attr, fallback):
        if value is not None:
            return float(value)
        given = getattr(exp, attr, None) if exp is not None else None
        return float(given) if given is not None else fallback
    start = default(start_time, "startTime", 0.0)
    stop = default(stop_time, "stopTime", start + 1.0)
    step = default(step, "stepSize", 1e-3)
    if not (stop > start and step > 0.0):
        raise ValueError(f"stop_time must be > start_time and step > 0, got start "
                         f"{start:g} s, stop {stop:g} s, step {step:g} s")
    known = {v.name: v for v in md.modelVariables}
    outputs = default_outputs(md) if outputs is None else list(outputs)
    missing = [n for n in outputs if n not in known]
    if missing or not outputs:
        raise ValueError(f"outputs must be variables of the FMU; it has no "
                         f"{', '.join(missing) or '(none given)'}")
    return {"start": start, "stop": stop, "step": step, "outputs": tuple(outputs)}


def default_outputs(md) -> list:
    """The outputs recorded when none are named: the tip position (else every output)."""
    names = {v.name for v in md.modelVariables}
    return [n for n in ("tip.x", "tip.y", "tip.z") if n in names] or \
        [v.name for v in md.modelVariables if v.causality == "output"]


def _runs(md, design: Design, start_values) -> list:
    """Typed start values of every run (the fixed ones, then the varied ones)."""
    from fmu_src.cli.options import checked_values
    fixed = checked_values(md, (start_values or {}).items())
    clash = sorted(set(fixed) & set(design.names))
    if clash:
        raise ValueError(f"start_values must not set the varied variables, got {clash}")
    return [dict(fixed, **checked_values(md, zip(design.names, (float(x) for x in row))))
            for row in design.values]


def _units(md, names) -> dict:
    """Unit of each named variable ("" when it has none)."""
    found = {}
    for v in md.modelVariables:
        if v.name in names:
            found[v.name] = v.unit or (v.declaredType.unit if v.declaredType else None) or ""
    return found


def run_sweep(fmu, design, *, outputs=None, start_values=None, start_time=None,
              stop_time=None, step=None, scheduler=None, n_workers=None,
              timeout: float = 10.0, progress: bool = False) -> SweepResult:
    """Run ``fmu`` once per row of ``design`` on dask; the outputs at the stop time.

    Parameters
    ----------
    fmu : str or Path
        An FMI 2.0 co-simulation FMU.
    design : Design or dict
        The runs (:func:`grid`, :func:`latin_hypercube`); a dict name -> values
        is taken as :func:`grid` of it.  Names are FMU parameters or inputs,
        values in their SI units (an Integer variable takes integral values).
    outputs : sequence of str, optional
        Variables whose values at the stop time are recorded (default: the
        tip position ``tip.x``, ``tip.y`` (, ``tip.z``)).
    start_values : dict, optional
        Name -> value set in every run (not a varied name).
    start_time, stop_time, step : float, optional
        Start, stop [s] and communication step [s] of every run (default: the
        FMU's default experiment, else 0, start + 1 and 1e-3).
    scheduler : str or distributed.Client, optional
        Where to run (see :func:`connect`): default a new LocalCluster.
    n_workers : int, optional
        Workers of the new LocalCluster (default: one per core).
    timeout : float
        Time [s] to wait for a scheduler at an address (default 10).
    progress : bool
        Show a progress bar (tqdm) of the finished runs (default False).

    Returns
    -------
    SweepResult
        One row per run in the design's order.

    Raises
    ------
    ValueError
        An unknown or unsettable variable, a value of the wrong type, bad
        times or outputs (before any run starts).
    ImportError
        dask.distributed (or, with ``progress``, tqdm) is missing.
    OSError
        The scheduler cannot be reached.
    """
    from fmpy import read_model_description
    design = design if isinstance(design, Design) else grid(design)
    md = read_model_description(str(fmu))
    if md.coSimulation is None:
        raise ValueError(f"fmu must be a co-simulation FMU, got {str(fmu)!r}")
    settings = _settings(md, start_time, stop_time, step, outputs)
    runs = _runs(md, design, start_values)
    data = Path(fmu).read_bytes()
    digest = hashlib.sha256(data).hexdigest()
    with connect(scheduler, n_workers, timeout) as client:
        rows = _compute(client, data, digest, runs, settings, progress)
    return SweepResult.from_rows(
        rows, design.names, design.values, settings["outputs"],
        units=_units(md, set(design.names) | set(settings["outputs"])), kind=design.kind,
        model=md.coSimulation.modelIdentifier, stop_time=settings["stop"])


def _compute(client, data, digest, runs, settings, progress) -> list:
    """Submit the runs, follow them with a bar, return the rows in design order."""
    from distributed import as_completed

    from ancf_model import progress as progress_mod
    from .worker import FmuCache, run_point
    client.register_plugin(FmuCache())
    shared = client.scatter(data, broadcast=True)
    futures = [client.submit(run_point, shared, digest, i, values, settings, pure=False)
               for i, values in enumerate(runs)]
    order = {f.key: i for i, f in enumerate(futures)}
    rows = [None] * len(futures)
    with progress_mod.bar(progress, len(futures), "sweep", "run") as shown:
        for future in as_completed(futures):
            rows[order[future.key]] = future.result()
            shown.update()
    return rows
