"""The plate FMUs (``build_fmu --element plate48|plate36|triangle27 --nx NX --ny NY``).

References: the library they wrap (``ancf_model.GeneralizedAlpha`` on the same model,
loads and steps: equal to round-off), ``ancf_model.solve_static`` (a clamped plate under
pressure, reached quasi-statically), the balance of forces (support reactions against
weight and applied loads), a free plate's rigid translation under pressure (analytic),
fmpy's and fmu-manipulation-toolbox's checks of the FMI standard.  The FMUs run in a
fresh interpreter outside the repository (``fmu_helpers.run_isolated``).
"""
import subprocess
import sys

import numpy as np
import pytest

import ancf_model as am
from fmu_helpers import REPO, built_plate, run_isolated
from test_fmu_engines import _problems, fmutool_check

#: the parameters the runs set (not the defaults: each mapping is exercised)
PARAMETERS = dict(length=0.8, width=0.4, thickness=0.008, youngs_modulus=5e10,
                  poisson_ratio=0.25, density=3000.0, damping=2e-4, gravity_x=0.5,
                  gravity_y=0.0,
                  gravity_z=-9.81, support=3, max_internal_step=2e-3, rho_inf=0.8)
#: ``support`` codes as the issue defines them
SUPPORTS = {0: None, 1: {0: "pinned"}, 2: {"left": "simply-supported"},
            3: {"left": "clamped"}}
DT, N_STEPS = 4e-3, 8


@pytest.fixture(scope="module")
def plate48(tmp_path_factory):
    return built_plate(tmp_path_factory, "plate48", 4, 2)


@pytest.fixture(scope="module")
def triangle27(tmp_path_factory):
    """An odd ny: the tip lies between two nodes."""
    return built_plate(tmp_path_factory, "triangle27", 2, 1)


@pytest.fixture(scope="module")
def plate36(tmp_path_factory):
    """Built through the command line (``ancf build``, which mirrors build_fmu)."""
    out = tmp_path_factory.mktemp("fmu_plate36_cli")
    proc = subprocess.run([sys.executable, "-m", "fmu_src.cli", "build", "--element",
                           "plate36", "--nx", "2", "--ny", "2", "--output", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out / "AncfPlate36.fmu"


def model_of(element, nx, ny, p):
    return am.rectangular_plate(element, length=p["length"], width=p["width"],
                                thickness=p["thickness"], nx=nx, ny=ny,
                                youngs_modulus=p["youngs_modulus"],
                                poisson_ratio=p["poisson_ratio"], density=p["density"],
                                damping=p.get("damping", 0.0),
                                supports=SUPPORTS[p["support"]])


def output_names(nx, ny):
    n = (nx + 1) * (ny + 1)
    names = [f"tip.{a}" for a in "xyz"] + [f"node[{i + 1}].{a}" for i in range(n)
                                           for a in "xyz"]
    names += [f"corner[{k}].{a}" for k in range(1, 5) for a in "xyz"]
    return names + [f"root.F_{a}" for a in "xyz"] + [f"energy.{k}" for k in
                                                   ("kinetic", "strain", "potential")]


def library_row(model, integ, nx, ny):
    """The outputs of :func:`output_names` from the library's stepper."""
    pos = integ.positions()
    corners = [0, nx, (nx + 1) * (ny + 1) - 1, (nx + 1) * ny]  # numbered row by row
    energies = integ.energies()
    return np.concatenate((model.tip_point(integ.state.q), pos.ravel(),
                           pos[corners].ravel(), integ.reaction().sum(axis=0),
                           [energies[k] for k in ("kinetic", "strain", "potential")]))


RUN = """
f = H.Fmu(ARGS["fmu"], "a")
status = f.initialize(ARGS["parameters"], ARGS["inputs"])
rows = [f.get(ARGS["names"])]
for k in range(ARGS["n"]):
    if k == ARGS["change_at"]:
        f.set(ARGS["change"])
    f.slave.doStep(k * ARGS["dt"], ARGS["dt"])
    rows.append(f.get(ARGS["names"]))
H.emit({"status": status, "rows": rows})
"""


@pytest.mark.parametrize("name, element, nx, ny", [("plate48", "plate48", 4, 2),
                                                   ("triangle27", "triangle27", 2, 1)])
def test_the_fmu_reproduces_the_library(name, element, nx, ny, request):
    """Nodal, tip and pressure inputs, changed halfway; every output at every step."""
    fmu = request.getfixturevalue(name)
    inputs = {"node[3].F_z": -2.0, "tip.F_x": 5.0, "tip.F_z": -20.0, "pressure": 300.0}
    change = {"pressure": -500.0, "tip.F_y": 3.0}
    out = run_isolated(RUN, fmu=str(fmu), parameters=PARAMETERS, inputs=inputs,
                       change=change, change_at=N_STEPS // 2, n=N_STEPS, dt=DT,
                       names=output_names(nx, ny))
    assert out["status"] == 0
    p, width = PARAMETERS, PARAMETERS["width"]
    model = model_of(element, nx, ny, p)
    integ = am.GeneralizedAlpha(model, h_max=p["max_internal_step"], rho_inf=p["rho_inf"],
                                gravity=(p["gravity_x"], p["gravity_y"], p["gravity_z"]),
                                forces={2: (0.0, 0.0, -2.0)}, pressure=300.0,
                                edge_loads={"right": np.array([5.0, 0.0, -20.0]) / width})
    rows = [library_row(model, integ, nx, ny)]
    for k in range(N_STEPS):
        if k == N_STEPS // 2:
            integ.set_loads(pressure=-500.0,
                            edge_loads={"right": np.array([5.0, 3.0, -20.0]) / width})
        assert integ.step_to(k * DT + DT), integ.message
        rows.append(library_row(model, integ, nx, ny))
    fmu_rows, rows = np.array(out["rows"]), np.array(rows)
    assert np.ptp(rows[:, 2]) > 1e-4  # the tip moved (0.1 mm and more)
    # the same code, loads and internal steps: round-off at most (measured 0, bit for bit)
    scale = np.max(np.abs(rows), axis=0) + 1e-300
    assert np.max(np.abs(fmu_rows - rows) / scale) < 1e-12


@pytest.mark.parametrize("name, identifier", [("plate48", "AncfPlate48"),
                                              ("triangle27", "AncfTriangle27"),
                                              ("plate36", "AncfPlate36")])
def test_the_plate_fmus_are_valid(name, identifier, request):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    path = request.getfixturevalue(name)
    assert path.name == f"{identifier}.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == identifier
    found = {v.name: v for v in md.modelVariables}
    for v in ("length", "width", "thickness", "youngs_modulus", "poisson_ratio", "density",
              "damping", "gravity_z", "support", "max_internal_step", "rho_inf",
              "node[1].F_x", "tip.F_z", "pressure", "node[1].z", "tip.y", "corner[4].x",
              "root.F_z", "energy.strain"):
        assert v in found, v
    assert found["pressure"].unit == "Pa" and found["pressure"].causality == "input"
    assert found["support"].type == "Integer" and (found["support"].min,
                                                   found["support"].max) == ("0", "3")
    assert "root.M_x" not in found  # plates have no nodal support moments


def test_fmu_manipulation_toolbox_finds_a_plate_fmu_compliant(triangle27):
    code, lines = fmutool_check(triangle27)
    text = "\n".join(lines)
    assert code == 0 and _problems(lines) == [], text
    assert "No semantic error against the FMI-2 standard." in text


STATES = """
import math
f = H.Fmu(ARGS["fmu"], "a")
f.initialize({"gravity_z": -9.81}, {"pressure": 200.0})
t = f.run(0.0, ARGS["dt"], 3)
state = f.slave.getFMUstate()
serialized = bytes(f.slave.serializeFMUstate(state))
f.run(t, ARGS["dt"], 3); reference = f.outputs()
f.slave.setFMUstate(state); f.run(t, ARGS["dt"], 3); again = f.outputs()
f.slave.setFMUstate(state)
f.set({"pressure": -400.0}); f.run(t, ARGS["dt"], 3); other = f.outputs()
f.slave.setFMUstate(state); f.run(t, ARGS["dt"], 3); restored = f.outputs()
fresh = H.Fmu(ARGS["fmu"], "fresh", unzipdir=f.unzipdir)
fresh.slave.setFMUstate(fresh.slave.deSerializeFMUstate(serialized))
fresh.run(t, ARGS["dt"], 3); deserialized = fresh.outputs()
# refusals: each leaves the state as it was
f.slave.setFMUstate(state); before = f.outputs()
f.set({"pressure": math.nan}); nan = f.call("doStep", t, ARGS["dt"])
f.set({"pressure": 1e13}); newton = f.call("doStep", t, ARGS["dt"])
unchanged = f.outputs() == before
f.set({"pressure": 200.0}); recovered = f.call("doStep", t, ARGS["dt"])
f.run(t + ARGS["dt"], ARGS["dt"], 2); after = f.outputs()
# two instances with other parameters, stepped in turn
b = H.Fmu(ARGS["fmu"], "b", unzipdir=f.unzipdir)
b.initialize({"youngs_modulus": 2e10, "support": 1}, {"tip.F_z": -5.0})
c = H.Fmu(ARGS["fmu"], "c", unzipdir=f.unzipdir)
c.initialize({"gravity_z": -9.81}, {"pressure": 200.0})
for k in range(6):
    b.slave.doStep(k * ARGS["dt"], ARGS["dt"]); c.slave.doStep(k * ARGS["dt"], ARGS["dt"])
H.emit({"reference": reference, "again": again, "other": other, "restored": restored,
        "deserialized": deserialized, "nan": nan, "newton": newton,
        "unchanged": unchanged, "recovered": recovered, "after": after,
        "interleaved": c.outputs(), "b": b.outputs(), "messages": f.messages})
"""


@pytest.fixture(scope="module")
def states(plate48):
    return run_isolated(STATES, fmu=str(plate48), dt=DT)


def test_state_rollback_and_serialization_are_bit_identical(states):
    assert states["again"] == states["reference"]
    assert states["other"] != states["reference"]  # the pressure input mattered
    assert states["restored"] == states["reference"]  # the state holds the inputs
    assert states["deserialized"] == states["reference"]


def test_refused_steps_discard_and_leave_the_state_unchanged(states):
    assert states["nan"] == 2 and states["newton"] == 2  # fmi2Discard
    discards = [m[2] for m in states["messages"] if m[0] == 2]
    # the message gives the input's declared unit (Pa), not the forces' N
    assert any("input pressure = nan Pa is not finite" in m for m in discards)
    assert any("failed" in m and "state is unchanged" in m for m in discards)
    assert states["unchanged"] and states["recovered"] == 0
    # after the refusals the run goes on as if they had not happened
    assert states["after"] == states["reference"]


def test_instances_are_isolated(states):
    assert states["interleaved"] == states["reference"]
    assert states["b"] != states["reference"]


BAD = """
out = {}
for name, value in ARGS["bad"]:
    f = H.Fmu(ARGS["fmu"], name)
    out[name] = [f.initialize({name: value}), [m[2] for m in f.messages if m[0] >= 3]]
    f.free()
H.emit(out)
"""


def test_bad_parameters_are_refused_naming_them(triangle27):
    bad = [("support", 4), ("poisson_ratio", 0.5), ("thickness", 0.0), ("damping", -0.1)]
    out = run_isolated(BAD, fmu=str(triangle27), bad=bad)
    for name, _ in bad:
        status, errors = out[name]
        assert status == 3 and any(name in m for m in errors), (name, errors)


def test_bad_meshes_are_refused_by_the_builder(tmp_path):
    import build_fmu

    for nx, ny, word in ((0, 2, "nx"), (2, 0, "ny"), (2.5, 2, "nx")):
        with pytest.raises(ValueError, match=word):
            build_fmu.build("plate48", output=tmp_path, nx=nx, ny=ny)
    proc = subprocess.run([sys.executable, "build_fmu.py", "--element", "plate48", "--ny",
                           "0", "--output", str(tmp_path)], cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "--ny: must be an integer >= 1" in proc.stderr


QUASI_STATIC = """
out = {}
for key, (parameters, inputs) in ARGS["cases"].items():
    f = H.Fmu(ARGS["fmu"], key)
    f.initialize(dict(parameters, max_internal_step=0.5, rho_inf=0.0), inputs)
    f.run(0.0, 0.5, ARGS["n"])
    out[key] = f.get(ARGS["names"])
    f.free()
H.emit(out)
"""


def test_the_supports_hold_the_loads(plate36):
    """support 0-3 against the balance of forces and the library's static solution.

    ``rho_inf = 0`` with steps of 0.5 s (ten times the first period) annihilates the
    motion: after 10 steps the plate rests in static equilibrium.  Free (0): a pressure
    translates the plate rigidly, z = p t^2 / (2 rho h), no reaction.  Pinned corner (1),
    gravity along the diagonal away from it, and simply supported edge x = 0 (2), gravity
    and a tip force along +x: the plate hangs at rest from its support, which carries the
    weight (and the force).  Clamped (3): pressure and a tip force as
    ``solve_static``.
    """
    p = dict(length=1.0, width=0.5, thickness=0.01, youngs_modulus=7e10,
             poisson_ratio=0.33, density=2700.0)
    mass, g = 2700.0 * 0.005, 9.81
    diagonal = np.array([1.0, 0.5, 0.0]) / np.sqrt(1.25)
    cases = {
        "free": ({"support": 0, "gravity_z": 0.0}, {"pressure": 30.0}),
        "pinned": ({"support": 1, "gravity_x": g * diagonal[0],
                    "gravity_y": g * diagonal[1], "gravity_z": 0.0}, {}),
        "simple": ({"support": 2, "gravity_x": g, "gravity_z": 0.0}, {"tip.F_x": 20.0}),
        "clamped": ({"support": 3, "gravity_z": 0.0}, {"pressure": -20.0, "tip.F_z": -4.0}),
    }
    names = output_names(2, 2)
    out = {k: np.array(v) for k, v in run_isolated(QUASI_STATIC, fmu=str(plate36),
                                                   cases=cases, n=10, names=names).items()}
    reaction = slice(len(names) - 6, len(names) - 3)
    z = out["free"][5:3 + 3 * 9:3]  # node[i].z
    # constant acceleration, integrated exactly (round-off of 10 steps)
    np.testing.assert_allclose(z, 30.0 / (2700.0 * 0.01) * 5.0**2 / 2, rtol=1e-9)
    np.testing.assert_array_equal(out["free"][reaction], 0.0)
    # the support carries the weight (and the force), to the residual motion: the
    # pinned plate's slowest swing about the corner has omega h ~ 1.5, which rho_inf = 0
    # damps least (measured 2.9e-9 of the weight pinned, 2.1e-10 simply supported)
    np.testing.assert_allclose(out["pinned"][reaction], -mass * g * diagonal, rtol=0,
                               atol=1e-7 * mass * g)
    np.testing.assert_allclose(out["simple"][reaction], (-mass * g - 20.0, 0.0, 0.0),
                               rtol=0, atol=1e-7 * mass * g)
    model = model_of("plate36", 2, 2, dict(p, support=3))
    st = am.solve_static(model, pressure=-20.0, edge_loads={"right": (0.0, 0.0, -8.0)})
    assert st.success, st.message
    nodes = out["clamped"][3:3 + 27].reshape(9, 3)
    w = np.max(np.abs(st.positions - model.mesh.positions))
    # the residual motion after 10 steps of 0.5 s: measured 1.4e-8 of the 1.2 mm
    # deflection (6e-12 while the solver still halved the first steps, which added
    # short, more strongly damping steps)
    np.testing.assert_allclose(nodes, st.positions, rtol=0, atol=1e-7 * w)
    np.testing.assert_allclose(out["clamped"][:3], st.tip, rtol=0, atol=1e-7 * w)
    # measured 1.2e-8 of the 14 N they hold
    np.testing.assert_allclose(out["clamped"][reaction], st.reactions.sum(axis=0),
                               rtol=0, atol=1e-7 * 14.0)
