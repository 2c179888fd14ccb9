"""The master algorithms of ``fmu_src.cosim`` against the monolithic library models.

Each system (``fmu_src.cosim.systems``) runs as FMUs under every scheme at three
communication steps and is compared with its one-model twin in ``ancf_model`` (same
internal step).  Theory of the observed orders (slope of log error over log step):

* constant inputs (zero-order hold), Jacobi and Gauss-Seidel: 1;
* extrapolated inputs (the line through the last two values at mid-step) and the
  iterative scheme's trapezoidal rule: 2, where no output depends algebraically on an
  input of its own loop - the PD-controlled tip;
* a carried beam's reaction depends on the root's acceleration through the beam's mass,
  and the carrier's acceleration on that reaction: an algebraic loop, which a hold
  delays by half a step, so every scheme is first order there; extrapolation still
  cuts the error (its constant is set by the root's share of the beam's mass over the
  cart's mass).

The masters run in their own interpreter (``run_isolated(repository=True)``), like every
FMU test.
"""
import numpy as np
import pytest

from fmu_helpers import REPO, built_companion, built_fmu, run_isolated

N_ELEMENTS = 2
OUTPUT = 0.04  # [s] where the results are compared
COMPANIONS = ("Cart", "MassSpringDamper", "PDController")
#: the very flexible pendulum for the cart, a stiffer beam for the PD tip (E = 2e10 Pa:
#: tip sag under its weight ~0.1 m); no structural damping
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = {name: str(built_companion(tmp_path_factory, name)) for name in COMPANIONS}
    out["AncfBeam2D"] = str(built_fmu(tmp_path_factory, "beam2d", N_ELEMENTS))
    out["AncfBeam2DCarried"] = str(built_fmu(tmp_path_factory, "beam2d", N_ELEMENTS,
                                             root="prescribed"))
    return out


STUDY = """
from fmu_src.cosim import systems
spec = getattr(systems, ARGS["spec"])(**ARGS["options"])
reference, out = None, {}
for algorithm, inputs in ARGS["schemes"]:
    res = systems.convergence(spec, ARGS["fmus"], algorithm, inputs, ARGS["steps"],
                              output_interval=ARGS["output"], reference=reference)
    reference = res.pop("reference")
    out[f"{algorithm}/{inputs}"] = res
H.emit(out)
"""


def study(fmus, spec, options, schemes, steps):
    return run_isolated(STUDY, timeout=900.0, repository=True, fmus=fmus, spec=spec,
                        options=dict(options, n_elements=N_ELEMENTS), schemes=schemes,
                        steps=steps, output=OUTPUT)


@pytest.fixture(scope="module")
def cart(fmus):
    # 0.2 s of the pendulum swinging on the cart, internal step 0.2 ms; undamped (the
    # default beam's damping matters only over the 2 s of the example)
    return study(fmus, "CartBeam", dict(stop_time=0.2, max_internal_step=2e-4,
                                        beam=PENDULUM),
                 [("jacobi", "constant"), ("gauss_seidel", "constant"),
                  ("jacobi", "extrapolated"), ("iterative", "extrapolated")],
                 [8e-3, 4e-3, 2e-3])


@pytest.fixture(scope="module")
def pd_tip(fmus):
    # proportional control (kd = 0): the README gives the orders with kd > 0
    beam = dict(PENDULUM, youngs_modulus=2e10)
    return study(fmus, "PdTip", dict(stop_time=0.2, max_internal_step=2e-4, kd=0.0,
                                     beam=beam),
                 [("jacobi", "constant"), ("gauss_seidel", "extrapolated"),
                  ("iterative", "extrapolated")], [4e-3, 2e-3, 1e-3])


def test_constant_inputs_are_first_order(cart, pd_tip):
    for scheme, result in (("jacobi/constant", cart), ("gauss_seidel/constant", cart),
                           ("jacobi/constant", pd_tip)):
        # theory 1; these steps sit in the asymptotic range (observed 1.00-1.04)
        assert 0.9 < result[scheme]["order"] < 1.1, (scheme, result[scheme])


def test_extrapolation_is_second_order_without_an_algebraic_loop(pd_tip):
    for scheme in ("gauss_seidel/extrapolated", "iterative/extrapolated"):
        res = pd_tip[scheme]
        assert 1.85 < res["order"] < 2.15, (scheme, res)  # theory 2 (observed 1.96, 2.02)
        assert all(e < 0.1 * c for e, c in zip(res["errors"],
                                                pd_tip["jacobi/constant"]["errors"]))


def test_the_carried_beams_inertia_loop_leaves_extrapolation_first_order(cart):
    constant = cart["jacobi/constant"]["errors"]
    for scheme in ("jacobi/extrapolated", "iterative/extrapolated"):
        errors = cart[scheme]["errors"]
        # first order at best (the loop; module docstring), so only: smaller than the
        # zero-order hold's at every step (observed 0.08-0.15 of it) and converging
        assert all(e < 0.2 * c for e, c in zip(errors, constant)), (scheme, errors)
        assert errors[0] > errors[1] > errors[2] > 0.0, (scheme, errors)
    # against the cart's travel in 0.2 s (0.025 m): every scheme is close at 2 ms
    assert all(cart[s]["errors"][-1] < 4e-4 for s in cart)


def test_iterations_converge_in_a_few_sweeps(cart, pd_tip):
    # Aitken-relaxed Gauss-Seidel sweeps on nearly linear loops reach rtol = 1e-8 in a
    # few sweeps (observed 2.3-3.0 per step)
    for result in (cart, pd_tip):
        assert all(k <= 4 for k in result["iterative/extrapolated"]["iterations"])
    assert all(k == 1 for k in cart["jacobi/constant"]["iterations"])


#: the same step as two half steps after every Discard, then the same run at the half step
DISCARDS = """
from fmu_src.cosim import simulate, systems
spec = systems.CartBeam(n_elements=ARGS["n"], stop_time=0.04, max_internal_step=2e-4)
system = spec.system(ARGS["fmus"])
beam = system.component("beam")
limited = system.replace(components=[system.component("cart"),
    type(beam)(beam.name, beam.fmu, dict(beam.start, max_internal_steps=5))])
out = {}
for name, sys_, h in (("refused", limited, 2e-3), ("half", system, 1e-3)):
    r = simulate(sys_, "jacobi", "extrapolated", step_size=h, output_interval=2e-3)
    out[name] = {"x": r["cart.x"].tolist(), "tip": r["beam.tip.y"].tolist(),
                 "stats": r.stats, "success": r.success}
none = simulate(limited, "jacobi", step_size=2e-3, rollback=False)
out["no_rollback"] = {"success": none.success, "message": none.message}
H.emit(out)
"""


def test_a_discard_is_retried_with_half_the_step(fmus):
    out = run_isolated(DISCARDS, repository=True, fmus=fmus, n=N_ELEMENTS)
    refused, half = out["refused"], out["half"]
    assert refused["success"] and refused["stats"]["discards"] == 20  # every 2 ms step
    # rolled back to the step's start and taken as two half steps: the run at 1 ms,
    # extrapolation included (its samples carry their own times), up to the round-off
    # of t_k + 1 ms against (2k + 1) 1 ms in the FMUs' clocks (observed 1 ulp)
    for key in ("x", "tip"):
        assert np.allclose(refused[key], half[key], rtol=1e-12, atol=1e-18)
    assert refused["stats"]["rollbacks"] == 20
    assert not out["no_rollback"]["success"]
    assert "beam refused the step" in out["no_rollback"]["message"]
    assert "max_internal_steps" in out["no_rollback"]["message"]  # the FMU's own words


CONTROL = """
from fmu_src.cosim import simulate, systems
spec = systems.CartBeam(n_elements=ARGS["n"], stop_time=0.2, max_internal_step=2e-4)
system = spec.system(ARGS["fmus"])
ref = spec.monolithic([0.04 * k for k in range(6)])
out = {}
for rtol in (1e-2, 1e-3):
    r = simulate(system, "jacobi", "extrapolated", step_size=1e-3, output_interval=0.04,
                 step_control=True, rtol=rtol)
    err = max(float(abs(r[k] - ref[k]).max()) for k in spec.observed)
    out[str(rtol)] = {"error": err, "stats": r.stats, "success": r.success,
                      "t": r.t.tolist()}
H.emit(out)
"""


def test_step_size_control_follows_the_tolerance(fmus):
    out = run_isolated(CONTROL, repository=True, fmus=fmus, n=N_ELEMENTS)
    loose, tight = out["0.01"], out["0.001"]
    assert loose["success"] and tight["success"]
    assert loose["t"] == pytest.approx([0.04 * k for k in range(6)], abs=1e-15)
    # a tighter coupling tolerance takes more steps and is more accurate
    assert tight["stats"]["steps"] > loose["stats"]["steps"]
    assert tight["error"] < loose["error"]


ORDERS_EXAMPLE = """
import contextlib, importlib.util, io
spec = importlib.util.spec_from_file_location("cosim_orders", ARGS["path"])
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
printed = io.StringIO()
with contextlib.redirect_stdout(printed):
    out = module.run(None, ARGS["n"], 0.08, schemes=[("jacobi", "constant")],
                     steps=[4e-3, 2e-3], names=["PdTip"], fmus=ARGS["fmus"], rtols=[1e-6])
H.emit({"result": out["PdTip"]["jacobi/constant"], "tolerance": out["tolerance"],
        "printed": printed.getvalue()})
"""


def test_the_orders_example_prints_its_table(fmus):
    """examples/cosim_orders.py (the README's tables), on a small case, and the
    iterative scheme at the monolithic model's own step, where it must match it to its
    coupling tolerance."""
    out = run_isolated(ORDERS_EXAMPLE, repository=True, fmus=fmus, n=N_ELEMENTS,
                       path=str(REPO / "examples" / "cosim_orders.py"))
    errors = out["result"]["errors"]
    assert len(errors) == 2 and 0.0 < errors[1] < errors[0]  # a zero-order hold converges
    printed = out["printed"]
    assert "| jacobi/constant | " in printed and "| observed order | theory |" in printed
    [(rtol, error, sweeps)] = out["tolerance"]
    assert rtol == 1e-6 and "| 1e-06 | " in printed
    # one internal step per communication step, the PD forces converged to the
    # trapezoidal mean: the monolithic model's own generalized-alpha step (rho_inf = 1
    # averages the spring and damper forces of the step's ends).  What is left is the
    # coupling tolerance: a force error of at most rtol x its scale (~40 N) moves the
    # tip by that over the tip stiffness 3 E I / L^3 = 422 N/m, 1e-7 m, twice that for
    # a dynamic response; the Jacobi runs above are ~1e-4 m off
    assert error < 2e-7 and error < 1e-2 * errors[1]
    # it did iterate (observed 1.76 sweeps per step at 4 elements): where the first
    # sweep's extrapolated forces already agree to rtol it stops there
    assert sweeps > 1.0


def test_bad_descriptions_and_options_are_refused_by_name():
    from fmu_src.cosim import Component, Connection, System, simulate

    a, b = Component("a", "a.fmu"), Component("b", "b.fmu")
    with pytest.raises(ValueError, match="component name must be an identifier"):
        Component("a.b", "x.fmu")
    with pytest.raises(ValueError, match="start value a.k must be a finite number"):
        Component("a", "x.fmu", {"k": float("nan")})
    with pytest.raises(ValueError, match="connection sample must be one of"):
        Connection("a.y", "b.u", sample="middle")
    with pytest.raises(ValueError, match="connection factor must be a finite non-zero"):
        Connection("a.y", "b.u", factor=0.0)
    with pytest.raises(ValueError, match="distinct names"):
        System("s", [a, a], [])
    with pytest.raises(ValueError, match=r"inputs connected more than once: \['b.u'\]"):
        System("s", [a, b], [Connection("a.y", "b.u"), Connection("a.z", "b.u")])
    with pytest.raises(ValueError, match="'c.u' names no component"):
        System("s", [a, b], [Connection("a.y", "c.u")])
    with pytest.raises(ValueError, match="step_size must be a finite number > 0"):
        System("s", [a], [], step_size=0.0)
    system = System("s", [a, b], [Connection("a.y", "b.u")])
    with pytest.raises(ValueError, match="algorithm must be one of"):
        simulate(system, "newton")
    with pytest.raises(ValueError, match="inputs must be one of"):
        simulate(system, inputs="cubic")
    with pytest.raises(ValueError, match="output_interval 0.0015 s must be a whole number"):
        simulate(system, output_interval=1.5e-3)
    with pytest.raises(ValueError, match="rtol must be a finite number > 0"):
        simulate(system, rtol=-1.0)


def test_the_master_does_not_travel_inside_the_fmus(fmus):
    import zipfile

    for path in fmus.values():  # build_fmu bundles fmu_src/runtime and ancf_model only
        with zipfile.ZipFile(path) as fmu:
            assert not [n for n in fmu.namelist() if "cosim" in n], path
