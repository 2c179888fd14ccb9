"""SSP 1.0 packages of ``fmu_src.cosim`` and the cart + carried beam example in every engine.

``examples/cosim_cart.py`` (run as ``ancf examples cosim_cart``) builds the FMUs, writes
``CartBeam.ssp`` and runs it with the project's masters, fmpy's ``simulate_ssp`` and the
monolithic library model (run once per session, shared with ``tests/test_examples.py``,
shortened to 0.1 s with a 2-element beam; the default is the 2 s, 8-element case).
The same package then runs unchanged in libcosim and Ecos: all are fixed-step Jacobi
masters with held inputs, so each must give the project's Jacobi numbers.  Every run is
in its own interpreter; a missing engine skips only outside CI (``CI`` set: it fails).
"""
import zipfile

import numpy as np
import pytest
from lxml import etree

from fmu_helpers import built_companion, built_fmu, cosim_cart_run, run_isolated
from test_fmu_engines import require

STOP, ELEMENTS = 0.1, 2  # [s]; beam elements of the example run
OBSERVED = ["cart.x", "beam.tip.x", "beam.tip.y", "beam.root.F_x"]


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The example's run, shared with tests/test_examples.py (one run per session)."""
    out, result, stdout, _ = cosim_cart_run(tmp_path_factory, STOP, ELEMENTS)
    return out, result, stdout


def test_example_writes_every_run_on_one_grid(example):
    out, result, stdout = example
    assert (out / "CartBeam.ssp").is_file()
    # the format the issue fixes: the time grid, then {"cart_x": [...], "tip": [[x, y],
    # ...]} for the monolithic model, each project scheme and fmpy's simulate_ssp
    runs = ("monolithic", "jacobi", "gauss_seidel", "iterative", "fmpy_ssp")
    assert list(result) == ["t", *runs]
    assert all(sorted(result[key]) == ["cart_x", "tip"] for key in runs)
    t = np.array(result["t"])
    assert np.allclose(t, 0.01 * np.arange(11), rtol=0, atol=1e-15)  # every 10 ms to 0.1 s
    mono = result["monolithic"]
    for key in runs:
        assert len(result[key]["cart_x"]) == len(t) and len(result[key]["tip"]) == len(t)
        assert np.array(result[key]["tip"]).shape == (len(t), 2)
        # all approach the monolithic model: with 1 ms steps the tip is within 1e-4 m
        # of it against a fall of 0.05 m (observed 2.5e-6 m Jacobi, 1.3e-6 m
        # Gauss-Seidel, 2.6e-7 m iterative); the cart, pushed only by the first swing,
        # within 5e-5 m of its 1.84e-3 m travel (observed 1.6e-5, 2.8e-5 and 2.1e-6 m: the
        # first-order lag of the reaction)
        off = np.abs(np.array(result[key]["tip"]) - np.array(mono["tip"]))
        assert off.max() < 1e-4, key
        assert np.max(np.abs(np.array(result[key]["cart_x"]) - mono["cart_x"])) < 5e-5
    # the pendulum falls: the tip's y drops by ~g t^2 / 2 = 0.049 m in 0.1 s
    assert -0.06 < mono["tip"][-1][1] < -0.03
    # fmpy's simulate_ssp is a fixed-step Jacobi master whose first inputs are 0: the
    # same as the project's, whose first exchange reads the FMUs' initial outputs (all
    # 0 here: cart at rest at the origin, no horizontal reaction of the straight beam)
    for a, b in ((result["fmpy_ssp"]["cart_x"], result["jacobi"]["cart_x"]),
                 (result["fmpy_ssp"]["tip"], result["jacobi"]["tip"])):
        assert np.allclose(a, b, rtol=1e-9, atol=1e-15)
    assert "iterative" in stdout


def test_the_package_validates_against_the_ssp_schema(example):
    from fmu_src.cosim import validate_ssp

    out, _, _ = example
    assert validate_ssp(out / "CartBeam.ssp") == []
    broken = out / "broken.ssp"
    with zipfile.ZipFile(out / "CartBeam.ssp") as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "SystemStructure.ssd":
                root = etree.fromstring(data)
                del root.attrib["version"]  # required by the schema
                data = etree.tostring(root)
            dst.writestr(item, data)
    problems = validate_ssp(broken)
    assert problems and "version" in problems[0]


ROUND_TRIP = """
from fmu_src.cosim import read_ssp, systems, write_ssp
spec = getattr(systems, ARGS["spec"])(n_elements=ARGS["n"])
system = spec.system(ARGS["fmus"])
path = write_ssp(system, "out/system.ssp", observed=["beam.tip.x"])
back = read_ssp(path, "extracted")
def norm(s):
    return {"name": s.name, "stop": s.stop_time, "step": s.step_size,
            "components": [(c.name, c.fmu.name, c.start) for c in s.components],
            "connections": [(c.source, c.target, c.factor, c.sample)
                            for c in s.connections]}
H.emit({"written": norm(system), "read": norm(back)})
"""


@pytest.mark.parametrize("spec", ["CartBeam", "SpringPendulum", "PdTip"])
def test_a_system_reads_back_as_written(spec, tmp_path_factory):
    fmus = {name: str(built_companion(tmp_path_factory, name))
            for name in ("Cart", "MassSpringDamper", "PDController")}
    fmus["AncfBeam2D"] = str(built_fmu(tmp_path_factory, "beam2d", ELEMENTS))
    fmus["AncfBeam2DCarried"] = str(built_fmu(tmp_path_factory, "beam2d", ELEMENTS,
                                              root="prescribed"))
    out = run_isolated(ROUND_TRIP, repository=True, fmus=fmus, spec=spec, n=ELEMENTS)
    # start values (Integer support included), factors (-1 of the spring pendulum's
    # force), samples ("start", "mean"), the experiment: all survive the package
    assert out["read"] == out["written"]


ENGINE = """
import numpy as np
from fmu_src.cosim import engines, read_ssp, simulate
system = read_ssp(ARGS["ssp"], "extracted")
n = round(ARGS["stop"] / system.step_size)
if ARGS["engine"] == "libcosim":
    t, values = engines.run_libcosim(ARGS["ssp"], system, ARGS["names"], n)
else:
    t, values = engines.run_ecos(ARGS["ssp"], system.step_size, ARGS["names"], n)
ours = simulate(system.replace(stop_time=ARGS["stop"]), "jacobi", "constant")
H.emit({"t": t.tolist(), "engine": {k: v.tolist() for k, v in values.items()},
        "ours": {k: ours[k][1:].tolist() for k in ARGS["names"]}, "t_ours": ours.t[1:].tolist()})
"""


@pytest.mark.parametrize("engine, module, install", [
    ("libcosim", "libcosimpy", 'pip install -e ".[test]"'),
    ("ecos", "ecospy", 'pip install -e ".[test]" and Debian\'s libtbb12 (apt-get install '
     'libtbb12)'),
], ids=["libcosim", "ecos"])
def test_the_same_package_runs_in_the_engine_as_in_our_jacobi(example, engine, module,
                                                               install):
    require(module, install)
    out, result, _ = example
    got = run_isolated(ENGINE, repository=True, ssp=str(out / "CartBeam.ssp"),
                       engine=engine, stop=STOP, names=OBSERVED)
    assert np.allclose(got["t"], got["t_ours"], rtol=1e-12, atol=0.0)  # 1 ms steps
    for name in OBSERVED:
        engine_values, ours = np.array(got["engine"][name]), np.array(got["ours"][name])
        scale = np.max(np.abs(ours))
        assert scale > 0.0, name  # the quantity moved (cart, tip, reaction)
        # same FMUs, same Jacobi exchange, same (t, h) up to the engines' clocks (a few
        # ulp, t as integer nanoseconds in libcosim, summed in Ecos): observed 2e-17 m
        # and 6e-13 relative for the reaction
        assert np.max(np.abs(engine_values - ours)) <= 1e-9 * scale, name
    # and so as close to the monolithic model as the project's Jacobi
    mono_tip = np.array(result["monolithic"]["tip"])[1:]
    tip = np.stack((got["engine"]["beam.tip.x"], got["engine"]["beam.tip.y"]), axis=1)
    assert np.max(np.abs(tip[9::10] - mono_tip)) < 1e-4
