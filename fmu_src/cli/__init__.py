"""``ancf``: the command line of ancf-fmu (``pip install .`` installs it).

Subcommands::

    ancf build [--element beam2d|beam3d|plate48|plate36|triangle27] [--elements N]
               [--nx NX] [--ny NY] [--binary ...] [--output DIR]
    ancf simulate MODEL.fmu [--stop-time S] [--step H] [--output-interval H]
                  [--set NAME=VALUE ...] [--input-file CSV] [--output CSV]
                  [--plot FILE] [--animate FILE]
    ancf static [--length L] [--elements N] [--lam LAMBDA | --tip-force FX FY [FZ]] ...
    ancf static --element plate48|plate36|triangle27 [--nx NX] [--ny NY]
                [--support EDGE=KIND ...] [--pressure P] [--edge-load FX FY FZ] ...
    ancf examples [NAME [ARGS ...]]
    ancf sweep MODEL.fmu (--grid NAME=VALUES ... | --sample NAME=LOW:HIGH ...)
               [--set NAME=VALUE ...] [--scheduler tcp://HOST:PORT | --workers N]
               [--output table.csv|table.parquet] [--plot FILE]

Exit codes: 0 success; 1 the FMU returned fmi2Discard, fmi2Error or fmi2Fatal
(``simulate``: the message says at which time and why), a static solve
failed, a build failed, an example failed (its own exit code), a sweep run
failed (its row says why) or the sweep's scheduler cannot be reached; 2 a usage
error (a bad option or value, an unknown FMU variable, a missing file).
"""
from __future__ import annotations

import argparse
import re
import sys

from . import commands, static, sweep

__all__ = ["main", "parser"]

class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in the help, except where the text already says it or there is none."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.default is None or action.default is False \
                or action.default == []:
            return text
        return super()._get_help_string(action)


_FORMATTER = _Formatter


class _Parser(argparse.ArgumentParser):
    """argparse that takes ``-2e3`` for a negative number, not an option.

    Python < 3.13 recognises ``-2000`` and ``-2.5`` only, so ``--pressure -2e3``
    was "expected one argument"; the subcommands are made of this class too.
    """

    _NEGATIVE = re.compile(r"^-(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?$")

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self._NEGATIVE  # argparse's own hook


def parser() -> argparse.ArgumentParser:
    """The ``ancf`` argument parser with its subcommands.

    Returns
    -------
    argparse.ArgumentParser
        ``build``, ``simulate``, ``static``, ``examples`` and ``sweep``; each
        subcommand's parser is ``args.command_parser`` after parsing (``build``
        hands its arguments to ``build_fmu.main``).
    """
    top = _Parser(
        prog="ancf", description="ANCF flexible beams and plates: build and simulate FMUs, "
        "solve static beam and plate cases, run the examples, run parameter sweeps on dask.",
        epilog="Exit codes: 0 success; 1 the FMU returned Discard, Error or Fatal, or a "
               "solve, build, example or sweep run failed (or the sweep's scheduler cannot "
               "be reached); 2 usage error.  "
               "'ancf COMMAND --help' lists a command's options.")
    sub = top.add_subparsers(dest="command", metavar="COMMAND", required=True)
    sub.add_parser("build", add_help=False, help="build an FMU (the options of build_fmu; "
                   "'ancf build --help' lists them)")
    for name, add, summary, text in (
            ("simulate", commands.add_simulate, "simulate an FMU with fmpy",
             commands.SIMULATE_HELP),
            ("static", static.add_static, "static equilibrium of a beam or plate (library)",
             static.HELP),
            ("examples", commands.add_examples, "list or run the examples",
             commands.EXAMPLES_HELP),
            ("sweep", sweep.add_sweep, "parameter study of FMU runs on dask", sweep.HELP)):
        p = sub.add_parser(name, formatter_class=_FORMATTER, help=summary, description=text)
        add(p)
        p.set_defaults(command_parser=p)
    return top


def main(argv=None) -> int:
    """Run ``ancf`` with ``argv``; returns the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name (default ``sys.argv[1:]``), e.g.
        ``["simulate", "dist/AncfBeam2D.fmu", "--stop-time", "1"]``.

    Returns
    -------
    int
        0 success; 1 the FMU returned fmi2Discard, fmi2Error or fmi2Fatal, a
        static solve, build, example or sweep run failed, or the sweep's
        scheduler cannot be reached.

    Raises
    ------
    SystemExit
        Usage errors (a bad option or value, an unknown FMU variable, a
        missing file) exit through argparse with code 2 and a one-line message.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    top = parser()
    if len(argv) >= 2 and argv[0] == "examples" and not argv[1].startswith("-"):
        # everything after the example's name is the example's (its --help too)
        args = top.parse_args(argv[:2])
        return commands.examples(args, argv[2:], args.command_parser)
    args, rest = top.parse_known_args(argv)
    if args.command == "build":
        import build_fmu
        try:
            build_fmu.main(rest, prog="ancf build")
        except SystemExit as exc:  # argparse and build errors carry their own exit code
            return int(exc.code or 0)
        return 0
    own = args.command_parser
    if args.command == "examples":
        return commands.examples(args, rest, own)
    if rest:
        own.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command == "simulate":
        return commands.simulate(args, own)
    if args.command == "sweep":
        return sweep.run(args, own)
    return static.run(args, own)


def console() -> None:
    """Entry point of the console script: exit with :func:`main`'s code."""
    sys.exit(main())
