"""``ancf simulate`` and ``ancf examples``: their options and what they do."""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from . import options
from .simulate import EXIT_FMU_FAILED, EXIT_OK, EXIT_USAGE, run, say, trajectory

SIMULATE_HELP = (
    "Simulate an FMI 2.0 co-simulation FMU with fmpy on a fixed communication grid.  "
    "The FMU's log messages go to stderr (Discard, Error and Fatal ones always).  "
    "Exits 1, saying at which time and why, when the FMU returns fmi2Discard, fmi2Error or "
    "fmi2Fatal; what was recorded until then is still written.")
EXAMPLES_HELP = ("Without NAME: list the gallery and the other example scripts of "
                 "examples/.  With NAME: run examples/NAME.py with the ARGS after it (its "
                 "exit code is ancf's; 'ancf examples NAME --help' lists its options).  "
                 "Gallery scripts write their figure and data into --output DIR (default "
                 "dist/gallery of the repository).")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: the gallery in the order it is listed (each is examples/NAME.py, run by a test)
GALLERY = ("cantilever_family", "rollup_beam", "rollup_plate", "sze_strip", "pendulum",
           "cable_pendulum_3d", "plate_pendulum", "cosim_cart")


#: (flag, type, metavar, help) of the options of ``ancf simulate`` with default None
_SIMULATE_OPTIONS = (
    ("--start-time", options.finite, "T0",
     "start time [s] (default: the FMU's default experiment, else 0)"),
    ("--stop-time", options.finite, "T1",
     "stop time [s] (default: the FMU's default experiment, else T0 + 1)"),
    ("--step", options.positive, "H",
     "communication step [s] (default: the FMU's default experiment stepSize, else 1e-3)"),
    ("--output-interval", options.positive, "H_OUT",
     "interval of the recorded rows [s], a multiple of the step (default: the step)"),
    ("--input-file", options.existing_file, "CSV",
     "input signals: a CSV with a 'time' column [s] and one column per input (fmpy's "
     "format); inputs not in it keep their start values (--set)"),
    ("--output", options.writable_file, "CSV", "write the recorded rows to this CSV file"),
    ("--plot", options.image_file, "FILE",
     "overview figure: deformed shapes, tip path, energy balance (.png, .pdf, .svg)"),
    ("--animate", options.movie_file, "FILE",
     "animation of the deformed beam (.gif; .mp4 needs ffmpeg: on PATH, or the extra "
     "mp4, imageio-ffmpeg)"),
)


def add_simulate(p: argparse.ArgumentParser) -> None:
    """Options of ``ancf simulate`` (times in seconds)."""
    p.add_argument("fmu", type=options.fmu_file, metavar="MODEL.fmu", help="the FMU")
    for flag, kind, metavar, text in _SIMULATE_OPTIONS:
        p.add_argument(flag, type=kind, default=None, metavar=metavar, help=text)
    p.add_argument("--set", type=options.assignment, action="append", default=[],
                   metavar="NAME=VALUE", dest="assignments",
                   help="start value of a parameter or input, e.g. --set support=2 "
                        "--set node[9].F_y=-0.5 (SI units of the variable; repeatable)")
    p.add_argument("--output-variables", nargs="+", default=None, metavar="NAME",
                   help="variables to record (default: all outputs)")
    p.add_argument("--quiet", action="store_true",
                   help="print only log messages of status Discard, Error or Fatal")
    p.add_argument("--debug-logging", action="store_true",
                   help="instantiate the FMU with logging on (its debug messages)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: when stderr is a terminal)")


def _times(args, md, parser) -> tuple:
    """Start, stop, step [s] and the recording stride from the options and the FMU."""
    exp = md.defaultExperiment
    start = args.start_time if args.start_time is not None else \
        float(exp.startTime) if exp is not None and exp.startTime is not None else 0.0
    stop = args.stop_time if args.stop_time is not None else \
        float(exp.stopTime) if exp is not None and exp.stopTime is not None else start + 1.0
    step = args.step if args.step is not None else \
        float(exp.stepSize) if exp is not None and exp.stepSize is not None else 1e-3
    if not stop > start:
        parser.error(f"argument --stop-time: must be > the start time {start:g} s, got {stop:g}")
    interval = step if args.output_interval is None else args.output_interval
    every = max(1, round(interval / step))
    if abs(every * step - interval) > 1e-9 * interval:
        parser.error(f"argument --output-interval: must be a multiple of the step {step:g} s, "
                     f"got {interval:g}")
    return start, stop, step, every


def _signals(path, md, parser):
    """The input file as fmpy's structured array, its columns checked against the inputs."""
    if path is None:
        return None
    from fmpy.util import read_csv
    try:
        signals = read_csv(str(path))
    except (ValueError, OSError) as exc:
        parser.error(f"argument --input-file: cannot read {str(path)!r}: {exc}")
    names = signals.dtype.names or ()
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    unknown = [n for n in names[1:] if n not in inputs]
    if not names or names[0] != "time" or unknown:
        parser.error(f"argument --input-file: the first column must be 'time' and the "
                     f"others inputs of the FMU; not inputs: {', '.join(unknown) or '-'}")
    return signals


def _pictures(args, result, md) -> None:
    """``--plot`` and ``--animate`` from the recorded rows (nodes joined by straight lines)."""
    from ancf_model import animation, plotting
    dim = 3 if any(v.name == "tip.z" for v in md.modelVariables) else 2
    traj = trajectory(result, dim)
    name = md.coSimulation.modelIdentifier
    if args.plot is not None:
        fig = plotting.plot_simulation(traj, title=f"{name} (fmpy), nodal outputs")
        fig.savefig(args.plot, dpi=110)
        say(f"wrote {args.plot}")
    if args.animate is not None:
        frames = animation.animate(traj, args.animate, title=name)
        say(f"wrote {args.animate} ({frames} frames)")


def simulate(args, parser) -> int:
    """``ancf simulate``; returns the exit code."""
    from fmpy import read_model_description
    from fmpy.util import write_csv
    md = read_model_description(str(args.fmu))
    if md.coSimulation is None:
        parser.error(f"{str(args.fmu)!r} is not a co-simulation FMU")
    start, stop, step, every = _times(args, md, parser)
    values = options.start_values(parser, md, args.assignments)
    signals = _signals(args.input_file, md, parser)
    known = {v.name for v in md.modelVariables}
    missing = [n for n in args.output_variables or () if n not in known]
    if missing:
        parser.error(f"argument --output-variables: the FMU has no {', '.join(missing)}")
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    try:
        outcome = run(str(args.fmu), md, start=start, stop=stop, step=step, every=every,
                      start_values=values, signals=signals, output=args.output_variables,
                      debug=args.debug_logging, quiet=args.quiet, progress=progress)
    except ImportError as exc:  # progress bar or plotting extra missing
        parser.error(str(exc))
    if outcome.result is not None and args.output is not None:
        write_csv(str(args.output), outcome.result)
        say(f"wrote {args.output} ({outcome.result.size} rows)")
    if outcome.result is not None and (args.plot or args.animate):
        _pictures(args, outcome.result, md)
    if outcome.failed:
        print(f"ancf simulate: error: {outcome.explain()}", file=sys.stderr)
        if not args.debug_logging and not any(s >= 2 for s, _ in outcome.messages):
            print("ancf simulate: the FMU gave no reason: run again with --debug-logging "
                  "(PythonFMU's binary passes the FMU's messages only with logging on)",
                  file=sys.stderr)
        return EXIT_FMU_FAILED
    _summary(outcome.result)
    return EXIT_OK


def _summary(result) -> None:
    """The last recorded row's time and tip on stdout."""
    names = result.dtype.names
    last = result[-1]
    tip = [f"{a} = {last[f'tip.{a}']:.6g} m" for a in "xyz" if f"tip.{a}" in names]
    print(f"finished at t = {last['time']:.6g} s ({result.size} rows)"
          + (f"; tip {', '.join(tip)}" if tip else ""))


def add_examples(p: argparse.ArgumentParser) -> None:
    """Options of ``ancf examples``."""
    p.add_argument("name", nargs="?", default=None, metavar="NAME",
                   help="example to run (without: list them)")


def _listing() -> dict:
    """Example name -> first line of its docstring: the gallery first, in its order.

    Scripts whose names start with ``_`` are helpers, not examples.
    """
    import ast
    found = {}
    paths = sorted(EXAMPLES.glob("[!_]*.py"),
                   key=lambda p: (GALLERY.index(p.stem) if p.stem in GALLERY
                                  else len(GALLERY), p.stem))
    for path in paths:
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        found[path.stem] = doc.strip().splitlines()[0] if doc.strip() else ""
    return found


def examples(args, rest, parser) -> int:
    """``ancf examples [NAME [ARGS ...]]``; returns the exit code."""
    if not EXAMPLES.is_dir():
        print(f"ancf examples: error: no examples folder at {EXAMPLES} (they come with a "
              "checkout of the repository, not with an installed wheel)", file=sys.stderr)
        return EXIT_USAGE
    listing = _listing()
    if args.name is None:
        if rest:
            parser.error(f"unrecognized arguments: {' '.join(rest)}")
        width = max(map(len, listing), default=0)
        heads = {"gallery": "Gallery (examples/NAME.py; --output DIR for the figure "
                            "and data):", "other": "Other examples:"}
        shown = None
        for name, line in listing.items():
            group = "gallery" if name in GALLERY else "other"
            if group != shown:
                print(("" if shown is None else "\n") + heads[group])
                shown = group
            print(f"  {name:<{width}}  {line}")
        return EXIT_OK
    if args.name not in listing:
        parser.error(f"argument NAME: no example {args.name!r}; there are "
                     f"{', '.join(listing)}")
    return subprocess.call([sys.executable, str(EXAMPLES / f"{args.name}.py"), *rest])
