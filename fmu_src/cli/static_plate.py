"""``ancf static`` for plates: a flat rectangular plate of the library.

The plate is :func:`ancf_model.rectangular_plate` (x in [0, L], y in [0, W],
z = 0; its material and geometry defaults are those of the plate FMUs that
``ancf build --element plate48`` makes: 1 m x 0.5 m x 10 mm aluminium on a
4 x 2 mesh, clamped along x = 0).  The loads are those of
:func:`ancf_model.solve_static`: a follower ``pressure`` [Pa], a dead line
load on the edge x = L (``edge_loads``, [N/m]), a tip force [N] at the node at
the centre of that edge, gravity.  The tip reported is ``Model.tip_point``,
the centre of the edge x = L.
"""
from __future__ import annotations

import argparse

from . import options

PLATES = ("plate48", "plate36", "triangle27")
EDGES = ("left", "right", "bottom", "top")
KINDS = ("free", "simply-supported", "clamped")
#: the default of an option that the element family does not have
NOT = object()


def support(text: str) -> tuple:
    """``EDGE=KIND`` -> ``(EDGE, KIND)`` with an edge and a support kind of the plates."""
    edge, sep, kind = (part.strip() for part in text.partition("="))
    if not sep or edge not in EDGES or kind not in KINDS:
        raise argparse.ArgumentTypeError(
            f"must be EDGE=KIND with EDGE one of {', '.join(EDGES)} and KIND one of "
            f"{', '.join(KINDS)}, got {text!r}")
    return edge, kind


def add_plate(p) -> None:
    """The options of the plate case only (SI units)."""
    p.add_argument("--width", type=options.positive, default=None, metavar="W",
                   help="width along y [m] (default: 0.5)")
    p.add_argument("--thickness", type=options.positive, default=None, metavar="H",
                   help="thickness [m] (default: 0.01)")
    p.add_argument("--poisson-ratio", type=options.poisson, default=None, metavar="NU",
                   help="Poisson's ratio [1], 0 <= NU < 0.5 (default: 0.33)")
    p.add_argument("--nx", type=options.count, default=None, metavar="NX",
                   help="cells along x (default: 4)")
    p.add_argument("--ny", type=options.count, default=None, metavar="NY",
                   help="cells along y (default: 2; odd: the tip is interpolated)")
    p.add_argument("--support", type=support, action="append", default=None,
                   metavar="EDGE=KIND", help="edge support, repeatable: EDGE left (x = 0), "
                   "right (x = L), bottom (y = 0), top (y = W); KIND free, simply-supported "
                   "(positions held) or clamped (positions and the slope across the edge "
                   "held) (default: left=clamped; given, only the edges given are held)")
    p.add_argument("--pressure", type=options.finite, default=None, metavar="P",
                   help="follower pressure [Pa] on the current normal (positive along +z "
                        "of the flat plate)")
    p.add_argument("--edge-load", type=options.finite, nargs=3, default=None,
                   metavar=("FX", "FY", "FZ"),
                   help="dead line load on the edge x = L [N/m] (per unit reference length)")


#: dest -> (beam default, plate default); ``static.py`` adds them to the beam's table
DEFAULTS = {"width": (NOT, 0.5), "thickness": (NOT, 0.01),
            "poisson_ratio": (NOT, 0.33), "nx": (NOT, 4), "ny": (NOT, 2),
            "support": (NOT, (("left", "clamped"),)), "pressure": (NOT, None),
            "edge_load": (NOT, None)}


def model(args, parser):
    """The plate of the options (a library ValueError becomes a usage error)."""
    import ancf_model as am
    try:
        return am.rectangular_plate(
            args.element, length=args.length, width=args.width, thickness=args.thickness,
            nx=args.nx, ny=args.ny, youngs_modulus=args.youngs_modulus,
            poisson_ratio=args.poisson_ratio, density=args.density,
            supports=dict(args.support))
    except ValueError as exc:
        parser.error(str(exc))


def loads(args, plate, parser) -> dict:
    """The full loads as ``load_history`` keywords; ``parser.error`` for a wrong one."""
    out = {}
    if args.pressure is not None:
        out["pressure"] = args.pressure
    if args.edge_load is not None:
        out["edge_loads"] = {"right": tuple(args.edge_load)}
    if args.tip_force is not None:
        if len(args.tip_force) != 3:
            parser.error(f"argument --tip-force: {args.element} needs 3 components, "
                         f"got {len(args.tip_force)}")
        if "tip" not in plate.mesh.node_sets:
            parser.error("argument --tip-force: with an odd --ny no node lies at the centre "
                         "of the edge x = L; use an even --ny, or --edge-load")
        out["forces"] = {plate.tip_node: list(args.tip_force)}
    if args.gravity:
        out["gravity"] = [0.0, 0.0, -9.81]
    if not out:
        parser.error(f"{args.element} needs a load: --pressure, --edge-load, --tip-force "
                     "or --gravity")
    return out


def describe(args, plate, loads) -> str:
    """The plate case in two lines: geometry and stiffness, supports and loads."""
    e, h, nu = args.youngs_modulus, args.thickness, args.poisson_ratio
    bending = e * h**3 / (12.0 * (1.0 - nu**2))
    held = ", ".join(f"{edge} {kind}" for edge, kind in args.support)
    told = []
    if "pressure" in loads:
        told.append(f"pressure {loads['pressure']:.6g} Pa")
    if "edge_loads" in loads:
        told.append("edge load (" + ", ".join(f"{c:.6g}" for c in loads["edge_loads"]["right"])
                    + ") N/m on x = L")
    if "forces" in loads:
        force = next(iter(loads["forces"].values()))
        told.append("tip force (" + ", ".join(f"{c:.6g}" for c in force) + ") N")
    if "gravity" in loads:
        told.append("gravity 9.81 m/s^2 along -z")
    return (f"{args.nx} x {args.ny} cells, {plate.n_elements} {args.element} elements, "
            f"L x W x h = {args.length:g} m x {args.width:g} m x {h:g} m, "
            f"D = E h^3/(12 (1 - nu^2)) = {bending:.6g} N m\n"
            f"supports: {held or 'none'}; loads: {'; '.join(told)}; tip = centre of x = L")
