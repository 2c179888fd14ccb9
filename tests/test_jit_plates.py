"""The compiled Kirchhoff plate kernels and time loop against the numpy path.

The numpy element kernels are the reference (their gradients and Hessians are
checked by complex step in tests/test_elements.py and tests/test_plates.py).
Kernel level: the compiled force, damping force, pressure force and element matrices of
plate48, plate36 and triangle27 agree with them to 1e-12 relative: the same
formulas summed in another order differ by ~1e-15 (measured 1e-16 .. 7e-15),
a wrong term by far more than 1e-12.  Loop level: tolerances and counters as in
tests/test_jit.py (module docstring there).
"""
import numpy as np
import pytest

import ancf_model as am
from ancf_model import assembly, plate_loads, system

from test_jit import assert_same, both

pytest.importorskip("numba")

#: relative agreement of compiled and numpy kernels (module docstring)
RTOL = 1e-12
ELEMENTS = ("plate48", "plate36", "triangle27")


def plate(element, nx=2, ny=2, **kw):
    kw.setdefault("supports", {"left": "clamped"})
    return am.rectangular_plate(element, length=1.0, width=0.6, thickness=0.01, nx=nx,
                                ny=ny, youngs_modulus=2.1e9, poisson_ratio=0.3,
                                density=7800.0, **kw)


def _kernels():
    from ancf_model.jit import kernel_package, steps
    return kernel_package().plates, steps


@pytest.mark.parametrize("element", ELEMENTS)
def test_compiled_plate_kernels_equal_the_numpy_kernels(element):
    plates, steps = _kernels()
    model = plate(element, damping=1e-3)
    rng = np.random.default_rng(1)
    q = model.q0 + 0.05 * rng.standard_normal(model.n_dof)  # a large, general deformation
    v, acc = rng.standard_normal(model.n_dof), rng.standard_normal(model.n_dof)
    mass, G, index, dofs, con = steps.element_arrays(model)[:5]
    nodal = np.concatenate((q.reshape(-1, 3), acc.reshape(-1, 3)), axis=1)

    def close(got, ref, what):
        assert np.max(np.abs(got - ref)) <= RTOL * np.max(np.abs(ref)), what

    out = np.zeros(model.n_dof)
    plates.force(G, index, dofs, con, mass, nodal, out)
    close(out, model.mass_matrix @ acc + assembly.internal_force(model, q, None), "force")
    out = np.zeros(model.n_dof)
    plates.damping_force(G, index, dofs, con, nodal, v.reshape(-1, 3), out)
    close(out, assembly.internal_force(model, q, v) - assembly.internal_force(model, q, None),
          "damping force")
    out = np.zeros(model.n_dof)
    plates.pressure_force(G, index, dofs, steps.element_arrays(model)[5], -70.0, nodal, out,
                          1.0)
    close(out, plate_loads.pressure_force(model, q, -70.0), "pressure force")
    n_e = model.element.element_dofs
    for damping, ref in ((False, system.stiffness_blocks), (True, system.damping_blocks)):
        blocks = np.zeros((model.n_elements, n_e, n_e))
        plates.blocks(G, index, con, nodal, damping, blocks)
        close(blocks, ref(model, q)[:model.n_elements], f"blocks, damping={damping}")


@pytest.mark.parametrize("element", ELEMENTS)
def test_damped_plate_under_gravity_and_loads_agrees_with_the_numpy_path(element):
    model = plate(element, damping=2e-3)
    forces = lambda t: {model.tip_node: (0.0, 0.5 * np.sin(200.0 * t), -2.0)}  # noqa: E731
    ref, jit = both(model, t_end=0.02, dt=1e-3, gravity=(0.0, 0.0, -9.81), rho_inf=0.8,
                    forces=forces, edge_loads={"top": (0.0, 0.0, -3.0)}, pressure=-40.0,
                    save_every=3)
    assert_same(ref, jit)
    assert ref.energies["work"][-1] != 0.0  # the loads did work


def test_undamped_plate_conserves_energy_on_the_compiled_path():
    model = plate("plate48", supports={"left": "simply-supported"})
    ref, jit = both(model, t_end=0.05, dt=1e-3, gravity=(0.0, 0.0, -9.81))
    assert_same(ref, jit)
    # rho_inf = 1: the total energy (kinetic + strain + work of gravity) stays within
    # 1e-6 of m g times the 0.1 m scale of the motion over 50 steps (Newton tolerance)
    weight = 7800.0 * 0.01 * 0.6 * 9.81
    assert np.max(np.abs(jit.energy - jit.energy[0])) < 1e-6 * weight * 0.1


def test_a_failed_plate_step_fails_alike_and_keeps_the_state():
    model = plate("plate36")
    bad = lambda t: {model.tip_node: (0.0, 0.0, np.nan if t > 0.0025 else 0.0)}  # noqa: E731
    out = []
    for flag in (False, True):
        s = am.GeneralizedAlpha(model, h_max=1e-3, gravity=(0.0, 0.0, -9.81), forces=bad,
                                jit=flag)
        assert s.path == ("numba" if flag else "numpy")
        assert s.step_to(0.002)
        before = s.state.copy()
        assert not s.step_to(0.004)
        np.testing.assert_array_equal(s.state.q, before.q)
        out.append(s)
    assert out[1].message == out[0].message


def test_plate_features_left_to_numpy_say_so():
    res = am.simulate(plate("plate48"), 2e-3, 1e-3, edge_moments={"right": 2.0})
    assert (res.stats["path"], res.stats["jit_reason"]) == \
        ("numpy", "edge moments not compiled")
    wide = plate("plate48", nx=8, ny=8)
    assert wide.linear_solver == "sparse"  # the band is too wide for the banded Cholesky
    step = am.GeneralizedAlpha(wide)
    assert (step.path, step.jit_reason) == \
        ("numpy", "sparse linear solver (SuperLU) not compiled")


def test_a_follower_pressure_set_while_running_acts_on_the_compiled_path():
    model = plate("plate48")
    out = []
    for flag in (False, True):
        s = am.GeneralizedAlpha(model, h_max=1e-3, gravity=(0.0, 0.0, -9.81), jit=flag)
        assert s.step_to(0.003)
        s.set_loads(pressure=-50.0)  # a follower load: its load stiffness in the matrix
        assert s.step_to(0.006)
        assert s.path == ("numba" if flag else "numpy")
        out.append(s)
    # the pressure acted alike on both (the same motion to round-off, module docstring;
    # without it the coordinates differ by 1.2e-5 m, 1e7 times the tolerance)
    scale = np.max(np.abs(out[0].state.q))
    np.testing.assert_allclose(out[1].state.q, out[0].state.q, rtol=0, atol=RTOL * scale)
    for key in ("n_newton", "n_factorizations"):
        assert getattr(out[1], key) == getattr(out[0], key), key
