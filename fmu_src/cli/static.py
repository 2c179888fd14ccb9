"""``ancf static``: a straight beam or a rectangular plate of the library under
static loads.

Beams (``--element beam2d|beam3d``): the default case is Mattiasson's
cantilever (clamped, vertical tip force, ``lam = P L^2 / (E I)`` = 10).
Plates (``--element plate48|plate36|triangle27``, :mod:`.static_plate`): a
flat plate clamped along x = 0 by default under a follower pressure, a line
load on the edge x = L and a tip force.  Either follows the load history in
``--steps`` equal load steps (:func:`ancf_model.solvers.history.load_history`),
prints the tip at every step and can write the deformed shapes, the
load-deflection curve (with Mattiasson's points when the case is his) and a
CSV table.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from . import options, static_plate

HELP = ("Static equilibrium of a straight beam (root at the origin, along +x) under a tip "
        "force and torque, or of a flat rectangular plate (--element plate48, plate36 or "
        "triangle27: x in [0, L], y in [0, W], z = 0; clamped along x = 0 unless --support "
        "says otherwise) under a follower pressure, a line load on the edge x = L and a tip "
        "force, followed in equal load steps from zero.  Default: Mattiasson's "
        "cantilever, a 2 m steel strip of 0.01 m x 0.01 m under a downward tip force "
        "lam = P L^2/(E I) = 10.  Options of the other family are usage errors.  "
        "Exits 1 when a load step cannot be solved.")
EXIT_OK, EXIT_FAILED = 0, 1
BEAMS = ("beam2d", "beam3d")
_NOT = static_plate.NOT
#: dest -> (beam default, plate default) of the options whose default is the family's
_DEFAULTS = {
    "length": (2.0, 1.0), "youngs_modulus": (2.07e11, 7e10), "density": (7800.0, 2700.0),
    "strain": ("elastic-line", _NOT), "elements": (16, _NOT), "rectangle": ((0.01, 0.01), _NOT),
    "tube": (None, _NOT), "root": ("clamped", _NOT), "lam": (None, _NOT),
    "tip_torque": (None, _NOT), **static_plate.DEFAULTS}


def add_static(p: argparse.ArgumentParser) -> None:
    """Options of ``ancf static`` (SI units)."""
    p.add_argument("--element", choices=BEAMS + static_plate.PLATES, default="beam2d",
                   help="beam or plate element")
    p.add_argument("--length", type=options.positive, default=None, metavar="L",
                   help="length along x [m] (default: 2.0 for a beam, 1.0 for a plate)")
    p.add_argument("--youngs-modulus", type=options.positive, default=None, metavar="E",
                   help="Young's modulus [Pa] (default: 2.07e11 for a beam, 7e10 for a "
                        "plate)")
    p.add_argument("--density", type=options.positive, default=None, metavar="RHO",
                   help="density [kg/m^3], only for --gravity (default: 7800 for a beam, "
                        "2700 for a plate)")
    p.add_argument("--tip-force", type=options.finite, nargs="+", default=None,
                   metavar="F", help="tip force components [N]: 2 in 2D, 3 in 3D (a plate: "
                   "at the node at the centre of the edge x = L, which needs an even --ny)")
    p.add_argument("--gravity", action="store_true",
                   help="add gravity, 9.81 m/s^2 along -y (beams) or -z (plates), scaled "
                        "with the load steps")
    p.add_argument("--steps", type=options.count, default=10, metavar="N",
                   help="equal load steps from zero to the full load")
    p.add_argument("--plot", type=options.image_file, default=None, metavar="FILE",
                   help="deformed shapes at every load step (.png, .pdf, .svg)")
    p.add_argument("--load-deflection", type=options.image_file, default=None, metavar="FILE",
                   help="load-deflection curve (with Mattiasson's points for his case)")
    p.add_argument("--output", type=options.writable_file, default=None, metavar="CSV",
                   help="table of load factor and tip position per step")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: when stderr is a terminal)")
    _add_beam(p.add_argument_group("beams (--element beam2d, beam3d)"))
    static_plate.add_plate(p.add_argument_group(
        "plates (--element plate48, plate36, triangle27)"))


def _add_beam(p) -> None:
    """The options of the beam case only."""
    p.add_argument("--strain", choices=("elastic-line", "green"), default=None,
                   help="strain model (default: elastic-line)")
    p.add_argument("--elements", type=options.count, default=None, metavar="N",
                   help="number of elements (default: 16)")
    sec = p.add_mutually_exclusive_group()
    sec.add_argument("--rectangle", type=options.positive, nargs=2, default=None,
                     metavar=("B", "H"), help="rectangular section, width and height "
                     "(in the bending plane) [m] (default: 0.01 0.01)")
    sec.add_argument("--tube", type=options.nonnegative, nargs=2, default=None,
                     metavar=("D_OUT", "D_IN"), help="circular tube, outer and inner "
                     "diameter [m] (D_IN = 0: a round bar)")
    p.add_argument("--root", choices=("clamped", "pinned"), default=None,
                   help="root support (default: clamped)")
    p.add_argument("--lam", type=options.positive, default=None, metavar="LAMBDA",
                   help="downward (-y) tip force as lam = P L^2/(E I) [1] (default 10 "
                        "unless --tip-force or --tip-torque is given; not with --tip-force)")
    p.add_argument("--tip-torque", type=options.finite, nargs="+", default=None, metavar="M",
                   help="tip torque [N m]: 1 value (about +z) in 2D, 3 in 3D")


def _family_defaults(args, parser) -> bool:
    """Fill in the element family's defaults; whether the case is a plate.

    An option of the other family is a usage error (``parser.error``).
    """
    plate = args.element not in BEAMS
    for dest, defaults in _DEFAULTS.items():
        default, given = defaults[plate], getattr(args, dest)
        if default is _NOT:
            if given is not None:
                parser.error(f"argument --{dest.replace('_', '-')}: an option of "
                             f"{'beams' if plate else 'plates'}, not of {args.element}")
        elif given is None:
            setattr(args, dest, default)
    if not plate and args.lam is not None and args.tip_force is not None:
        parser.error("argument --lam: not allowed with argument --tip-force")
    return plate


def _model(args, parser):
    """The beam of the options."""
    import ancf_model as am
    if args.tube is not None and not args.tube[0] > args.tube[1]:
        parser.error(f"argument --tube: D_OUT must be > D_IN, got {args.tube[0]:g} m and "
                     f"{args.tube[1]:g} m")
    sec = am.tube(*args.tube) if args.tube is not None else am.rectangle(*args.rectangle)
    return am.straight_beam(args.element, length=args.length, n_elements=args.elements,
                            youngs_modulus=args.youngs_modulus, density=args.density,
                            area=sec.area, second_moment=sec.second_moment, root=args.root,
                            strain=args.strain)


def _loads(args, model, parser) -> dict:
    """The full loads as ``load_history`` keywords; ``parser.error`` for wrong sizes."""
    dim = model.dim
    if args.tip_force is not None and len(args.tip_force) != dim:
        parser.error(f"argument --tip-force: {args.element} needs {dim} components, "
                     f"got {len(args.tip_force)}")
    n_torque = 1 if dim == 2 else 3
    if args.tip_torque is not None and len(args.tip_torque) != n_torque:
        parser.error(f"argument --tip-torque: {args.element} needs {n_torque} value(s), "
                     f"got {len(args.tip_torque)}")
    force = args.tip_force
    if force is None and args.tip_torque is None or args.lam is not None:
        lam = 10.0 if args.lam is None else args.lam
        force = [0.0, -lam * model.EI / model.length**2] + [0.0] * (dim - 2)
    loads = {"forces": None if force is None else {model.tip_node: force}}
    if args.tip_torque is not None:
        torque = args.tip_torque[0] if dim == 2 else args.tip_torque
        loads["torques"] = {model.tip_node: torque}
    if args.gravity:
        loads["gravity"] = [0.0, -9.81] + [0.0] * (dim - 2)
    return loads


def mattiasson_case(args, loads) -> bool:
    """Whether the case is Mattiasson's: clamped, a tip force along -y only."""
    force = (loads.get("forces") or {}).values()
    f = next(iter(force), None)
    return (args.root == "clamped" and f is not None and "torques" not in loads
            and "gravity" not in loads and f[1] < 0.0
            and all(c == 0.0 for i, c in enumerate(f) if i != 1))


def run(args, parser) -> int:
    """``ancf static``; returns the exit code (usage errors through ``parser.error``)."""
    from ancf_model.solvers.history import load_history
    plate = _family_defaults(args, parser)
    if plate:
        model = static_plate.model(args, parser)
        loads = static_plate.loads(args, model, parser)
        head = static_plate.describe(args, model, loads)
    else:
        model = _model(args, parser)
        loads = _loads(args, model, parser)
        head = _describe(model, loads)
    factors = np.linspace(0.0, 1.0, args.steps + 1)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    try:
        hist = load_history(model, factors, progress=progress, **loads)
    except ImportError as exc:
        parser.error(str(exc))
    _print(model, hist, head)
    if args.output is not None:
        _table(args.output, hist, model.dim)
    if args.plot is not None or args.load_deflection is not None:
        from .static_plots import pictures
        pictures(args, model, hist, loads, not plate and mattiasson_case(args, loads))
    if not hist.success:
        print(f"ancf static: error: {hist.message}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _describe(model, loads) -> str:
    """The beam case in one line."""
    f = next(iter((loads.get("forces") or {}).values()), None)
    return (f"{model.n_elements} {model.element.name} elements, L = {model.length:g} m, "
            f"EI = {model.EI:.6g} N m^2" + ("" if f is None else ", tip force ("
                                            + ", ".join(f"{c:.6g}" for c in f) + ") N"))


def _print(model, hist, head: str) -> None:
    """The case and the tip at every load step, on stdout."""
    print(head)
    print("load factor " + " ".join(f"  tip.{a} [m]" for a in "xyz"[:model.dim]))
    for factor, tip in zip(hist.load_factor, hist.tip):
        print(f"{factor:11.4f} " + " ".join(f"{c:12.6g}" for c in tip))


def _table(path, hist, dim) -> None:
    """CSV of load factor and tip position per step."""
    header = "load_factor," + ",".join(f"tip.{a}" for a in "xyz"[:dim])
    np.savetxt(path, np.column_stack((hist.load_factor, hist.tip)), delimiter=",",
               header=header, comments="", fmt="%.12g")
