"""Kirchhoff plates: ``am.rectangular_plate("plate48" | "plate36" | "triangle27", ...)``
(``"triangle27"`` is the Specht triangle, ``"triangle27-bciz"`` the BCIZ one).

References: complex-step derivatives of the energy and of the internal
forces (the analytic gradient and tangent), rigid-motion invariance, mass
and gravity sums, Timoshenko's linear plate deflections and the square
plate's frequencies (tests/data/kirchhoff_plates.csv), energy conservation
of a swinging plate.
"""
import csv
from pathlib import Path

import numpy as np
import pytest

import ancf_model as am
from ancf_model import assembly

E, NU, H, RHO = 2.1e11, 0.3, 0.01, 7800.0
D = E * H**3 / (12 * (1 - NU**2))
EDGES = ("left", "right", "bottom", "top")


def reference():
    path = Path(__file__).parent / "data" / "kirchhoff_plates.csv"
    rows = [r for r in csv.reader(line for line in path.open() if not line.startswith("#"))]
    return {(q, case): float(v) for q, case, v in rows}


def square(n, supports=None, element="plate48", **kw):
    return am.rectangular_plate(element, length=1.0, width=1.0, thickness=H, nx=n, ny=n,
                                youngs_modulus=E, poisson_ratio=NU, density=RHO,
                                supports=supports, **kw)


def deformed(model, seed=0, size=0.05):
    rng = np.random.default_rng(seed)
    return model.q0 + size * rng.standard_normal(model.n_dof)


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27",
                                     "triangle27-bciz"])
def test_energy_gradient_and_tangent_match_complex_step(element):
    model = am.rectangular_plate(element, length=0.6, width=0.3, thickness=0.02, nx=2, ny=2,
                                 youngs_modulus=1e7, poisson_ratio=0.3, density=1000.0)
    q = deformed(model)
    _, fe, ke = assembly.element_kernels(model, q, 2)
    f = assembly.scatter(model, fe)
    k = assembly.full_csr(model, ke).toarray()
    h = 1e-30
    for j in np.random.default_rng(1).choice(model.n_dof, 12, replace=False):
        dq = np.zeros(model.n_dof, dtype=complex)
        dq[j] = 1j * h
        energy = np.sum(assembly.element_kernels(model, q + dq, 0)[0])
        force = assembly.scatter(model, assembly.element_kernels(model, q + dq, 1)[1])
        # complex step: exact to round-off (no subtraction), relative 1e-12 of the scale
        assert energy.imag / h == pytest.approx(f[j], rel=1e-10, abs=1e-10 * np.abs(f).max())
        np.testing.assert_allclose(force.imag / h, k[:, j], rtol=0,
                                   atol=1e-10 * np.abs(k).max())
    np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-12 * np.abs(k).max())  # symmetric


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27",
                                     "triangle27-bciz"])
def test_rigid_motion_gives_no_strain_and_no_force(element):
    model = square(2, element=element)
    c, s = np.cos(0.7), np.sin(0.7)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]) @ np.array([[c, -s, 0], [s, c, 0],
                                                                     [0, 0, 1]])
    rows = model.q0.reshape(model.n_nodes, -1, 3) @ rot.T
    rows[:, 0] += (0.3, -2.0, 5.0)
    q = rows.ravel()
    energy, fe = assembly.element_kernels(model, q, 1)
    # U is a difference of O(E h) terms: round-off 1e-16 of E h * area = 2e9 J
    assert abs(np.sum(energy)) < 1e-6
    assert np.abs(assembly.scatter(model, fe)).max() < 1e-4  # round-off of forces ~ E h 1e-16


@pytest.mark.parametrize("element", ["plate48", "plate36", "triangle27",
                                     "triangle27-bciz"])
def test_mass_and_gravity_sum_to_the_plate(element):
    model = am.rectangular_plate(element, length=0.6, width=0.3, thickness=0.01, nx=3, ny=2,
                                 youngs_modulus=1e5, poisson_ratio=0.3, density=7810.0)
    mass = 0.6 * 0.3 * 0.01 * 7810.0
    u = np.zeros(model.n_dof)
    u.reshape(model.n_nodes, -1, 3)[:, 0, 2] = 1.0  # rigid translation along z
    assert u @ (model.mass_matrix @ u) == pytest.approx(mass, rel=1e-13)  # exact quadrature
    g = model.gravity_force((0.0, 0.0, -9.81)).reshape(model.n_nodes, -1, 3)
    assert np.sum(g[:, 0, 2]) == pytest.approx(-9.81 * mass, rel=1e-13)
    assert model.mass == pytest.approx(mass, rel=1e-13)


@pytest.mark.parametrize("case", ["simply-supported", "clamped"])
def test_linear_deflections_match_timoshenko(case):
    """8 x 8 elements, a 1 kN/m^2 pressure and a 1 kN central load (w/h ~ 0.02: linear)."""
    ref = reference()
    model = square(8, {e: case for e in EDGES})
    centre = 4 * 9 + 4
    st = am.solve_static(model, distributed=(0.0, 0.0, -1000.0))
    assert st.success, st.message
    w = -st.positions[centre, 2] * D / 1000.0
    # Timoshenko's coefficients are rounded to 3 figures (0.5 e-5); measured 0.06 % and
    # 0.4 % off; the bar is 1 %
    assert w == pytest.approx(ref[("w_pressure", case)], rel=1e-2)
    st = am.solve_static(model, forces={centre: (0.0, 0.0, -1000.0)})
    assert st.success, st.message
    w = -st.positions[centre, 2] * D / 1000.0
    # a point load converges slower (the Kirchhoff solution's log singularity in the
    # moments): measured 0.6 % (SS) and 0.4 % (clamped) low at 8 x 8
    assert w == pytest.approx(ref[("w_point", case)], rel=1e-2)
    assert np.sum(st.reactions[:, 2]) == pytest.approx(1000.0, rel=1e-8)  # equilibrium


@pytest.mark.parametrize("element, side", [("plate36", 1), ("triangle27-bciz", 1),
                                           ("triangle27", -1)])
@pytest.mark.parametrize("case, tol", [("simply-supported", 1e-2), ("clamped", 1.5e-2)])
def test_nonconforming_elements_converge_at_second_order_to_timoshenko(element, side, case,
                                                                       tol):
    """The ACM rectangle and the BCIZ triangle (cells split along parallel diagonals)
    converge from the flexible side (``side`` 1), the Specht triangle from the stiff
    side (-1), O(h^2)."""
    ref = reference()[("w_pressure", case)]
    w = []
    for n in (4, 8, 16):
        st = am.solve_static(square(n, {e: case for e in EDGES}, element=element),
                             distributed=(0.0, 0.0, -1000.0))
        assert st.success, st.message
        w.append(-st.positions[(n // 2) * (n + 1) + n // 2, 2] * D / 1000.0)
    # 16 x 16 against the 3-figure table values, which are themselves rounded (clamped:
    # 0.00126 for 0.0012653, 0.4 % low): measured +0.41 % / +0.49 % / -0.32 % (SS) and
    # +1.2 % / +1.4 % / -0.78 % (clamped) for plate36 / BCIZ / Specht
    assert w[-1] == pytest.approx(ref, rel=tol)
    assert side * (w[0] - w[1]) > 0 and side * (w[1] - w[2]) > 0  # monotone
    assert side * (w[2] - ref) > -0.005 * ref                       # from that side
    rate = np.log2((w[0] - w[1]) / (w[1] - w[2]))
    # successive differences shrink by 2^2 for an O(h^2) element; measured 1.8-2.05
    # except the clamped triangles, 1.43 (BCIZ) and 1.75 (Specht) on 4-8-16 (not yet
    # asymptotic)
    low = {("triangle27-bciz", "clamped"): 1.3, ("triangle27", "clamped"): 1.6}.get(
        (element, case), 1.7)
    assert low < rate < 2.3, (rate, w)


@pytest.mark.parametrize("case, supports, modes", [
    ("simply-supported", {e: "simply-supported" for e in EDGES}, (1, 2, 4)),
    ("clamped", {e: "clamped" for e in EDGES}, (1, 2, 4)),
    ("cantilever", {"left": "clamped"}, (1, 2, 3)),
])
def test_square_plate_frequencies(case, supports, modes):
    ref = reference()
    lam = am.natural_frequencies(square(8, supports), max(modes)) * np.sqrt(RHO * H / D)
    for mode in modes:
        # 8 x 8 bicubic elements: measured within 0.08 % (SSSS 4th mode 0.013 %, CCCC 4th
        # 0.08 %); the bar is 1 %
        assert lam[mode - 1] == pytest.approx(ref[(f"lambda_{mode}", case)], rel=1e-2)


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
def test_swinging_plate_conserves_energy():
    """A soft plate hanging from a pinned corner swings and bends under gravity."""
    model = am.rectangular_plate("plate48", length=0.6, width=0.3, thickness=0.01, nx=2, ny=2,
                                 youngs_modulus=1e6, poisson_ratio=0.3, density=7810.0,
                                 supports={0: "pinned"})
    integ = am.GeneralizedAlpha(model, h_max=2e-3, gravity=(0.0, 0.0, -9.81))
    e0, worst, peak = sum(integ.energies().values()), 0.0, 0.0
    for k in range(1, 6):
        assert integ.step_to(0.04 * k), integ.message
        e = integ.energies()
        peak = max(peak, e["kinetic"])
        worst = max(worst, abs(e["kinetic"] + e["strain"] + e["potential"] - e["work"] - e0))
    assert peak > 0.1  # it falls: kinetic energy of order m g z
    # rho_inf = 1: energy error O(h^2) of the nonlinear forces; measured below 1e-3 of peak
    assert worst < 3e-3 * peak


@pytest.mark.usefixtures("time_loop_path")  # both paths (tests/conftest.py)
def test_plate_pendulum_conserves_energy():
    """The plate pendulum of REFERENCE.md 4 (after Mikkola & Shabana 2003): 0.6 x 0.3 x
    0.01 m, rho = 7810, E = 1e5 Pa, nu = 0.3, the corner (0, 0) pinned (a spherical
    joint), released at rest under gravity; 4 x 2 plate48, the first 0.3 s (its far edge
    falls 0.44 m; next to the joint the plate stretches to 2.2 times its length)."""
    model = am.rectangular_plate("plate48", length=0.6, width=0.3, thickness=0.01, nx=4,
                                 ny=2, youngs_modulus=1e5, poisson_ratio=0.3, density=7810.0,
                                 supports={0: "pinned"})
    drift = []
    for dt in (1e-3, 5e-4):
        sim = am.simulate(model, t_end=0.3, dt=dt, gravity=(0.0, 0.0, -9.81), rho_inf=1.0,
                          save_every=round(0.01 / dt))
        assert sim.success, sim.message
        peak = sim.energies["kinetic"].max()
        assert peak > 0.5 * model.mass * 9.81 * 0.2  # it falls: T ~ m g z
        drift.append(np.max(np.abs(sim.energy - sim.energy[0])) / peak)
    # rho_inf = 1: no numerical dissipation, the energy error is the scheme's O(h^2) on
    # the nonlinear forces: 1e-3 of the peak kinetic energy is the bound used for the
    # beam pendulum; measured 2.4e-5 and 6.1e-6
    assert drift[0] < 1e-3
    assert 3.0 < drift[0] / drift[1] < 5.0  # second order: halving h divides it by ~4


@pytest.mark.parametrize("kw, word", [
    (dict(ny=0), "ny"),
    (dict(poisson_ratio=0.5), "poisson_ratio"),
    (dict(thickness=0.0), "thickness"),
    (dict(damping=-0.1), "damping"),
    (dict(supports={"front": "clamped"}), "edge"),
    (dict(supports={"left": "pinned"}), "support of edge"),
    (dict(supports={3: "simply-supported"}), "support at node"),
])
def test_bad_plate_input_is_refused(kw, word):
    args = dict(length=1.0, width=1.0, thickness=0.01, nx=2, ny=2, youngs_modulus=E,
                poisson_ratio=NU, density=RHO)
    args.update(kw)
    with pytest.raises(ValueError, match=word):
        am.rectangular_plate("plate48", **args)


def annulus_deflection(r, inner, outer, q):
    """Axisymmetric Kirchhoff plate clamped at both radii under pressure q [Pa]:
    ``w = q r^4 / 64 D + c1 + c2 r^2 + c3 ln r + c4 r^2 ln r`` with the four clamped
    conditions ``w = w' = 0`` solved for ``c`` (the general solution of D lap^2 w = q)."""
    rows, rhs = [], []
    for x in (inner, outer):
        rows += [[1, x * x, np.log(x), x * x * np.log(x)], [0, 2 * x, 1 / x, 2 * x * np.log(x) + x]]
        rhs += [-q * x**4 / (64 * D), -q * x**3 / (16 * D)]
    c = np.linalg.solve(rows, rhs)
    return q * r**4 / (64 * D) + c[0] + c[1] * r * r + c[2] * np.log(r) + c[3] * r * r * np.log(r)


def polar(u, v):
    return np.stack((u * np.cos(v), u * np.sin(v), 0 * u), axis=-1)


@pytest.mark.parametrize("element, symmetry", [("plate48", ((), (), (2,), (2,))),
                                               ("plate36", ((), (), (2,)))])
def test_polar_annulus_matches_the_axisymmetric_solution(element, symmetry):
    """A quarter annulus r in [0.5, 1] on a polar parametrisation, clamped at both radii,
    with symmetry (r_theta . e_z = 0) on the straight edges, under 1 kPa."""
    n = 8
    model = am.mapped_plate(element, polar, u=(0.5, 1.0), v=(0.0, np.pi / 2), nu=n, nv=n,
                            thickness=H, youngs_modulus=E, poisson_ratio=NU, density=RHO,
                            supports={"left": "clamped", "right": "clamped",
                                      "bottom": symmetry, "top": symmetry})
    # the area of the interpolated (Hermite) geometry: O(h^4), measured 4.1e-6 at 8 cells
    assert model.mass == pytest.approx(RHO * H * np.pi / 4 * (1 - 0.25), rel=1e-5)
    st = am.solve_static(model, distributed=(0.0, 0.0, -1000.0))
    assert st.success, st.message
    w = st.positions[:, 2].reshape(n + 1, n + 1)
    # 8 x 8: measured 5.5e-5 (4 x 4: 8.4e-4); a law written without the reference metric
    # is off by the factor (r / dr)^2 on the stiffness across the rings
    assert w[0, n // 2] == pytest.approx(annulus_deflection(0.75, 0.5, 1.0, -1000.0),
                                         rel=2e-4)
    # axisymmetric: the same on every ray, measured 4e-8 relative
    assert np.ptp(w[:, n // 2]) < 1e-6 * abs(w[0, n // 2])


def test_a_mapped_rectangle_equals_the_cartesian_one():
    """x = u^2 on u in [1, 2]: the rectangle [1, 4] x [0, 1] in a non-uniform parametrisation."""
    sup = {e: "clamped" for e in EDGES}
    kw = dict(thickness=H, youngs_modulus=E, poisson_ratio=NU, density=RHO, supports=sup)
    cartesian = am.rectangular_plate("plate48", length=3.0, width=1.0, nx=12, ny=4,
                                     origin=(1.0, 0.0, 0.0), **kw)
    mapped = am.mapped_plate("plate48", lambda u, v: np.stack((u * u, v, 0 * u), axis=-1),
                             u=(1.0, 2.0), v=(0.0, 1.0), nu=12, nv=4, **kw)
    assert mapped.mass == pytest.approx(cartesian.mass, rel=1e-12)
    w = [am.solve_static(m, distributed=(0.0, 0.0, -1000.0)).positions[:, 2].min()
         for m in (cartesian, mapped)]
    # two different meshes of one plate: discretisation differences, measured 1.7e-5
    assert w[1] == pytest.approx(w[0], rel=2e-4)
    np.testing.assert_allclose(am.natural_frequencies(mapped, 2),
                               am.natural_frequencies(cartesian, 2), rtol=2e-4)


def test_a_curved_reference_is_stress_free():
    """A quarter cylinder: zero energy and force at rest, and after a rigid motion."""
    model = am.mapped_plate("plate48", lambda u, v: np.stack((np.cos(u), np.sin(u), v), -1),
                            u=(0.0, np.pi / 2), v=(0.0, 0.5), nu=4, nv=2, thickness=H,
                            youngs_modulus=E, poisson_ratio=NU, density=RHO)
    for q in (model.q0, (model.q0.reshape(model.n_nodes, 4, 3) @ np.array(
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).T).ravel()):
        energy, fe = assembly.element_kernels(model, q, 1)
        # round-off of E h-scaled terms (see test_rigid_motion_gives_no_strain_and_no_force)
        assert abs(np.sum(energy)) < 1e-6
        assert np.abs(assembly.scatter(model, fe)).max() < 1e-3
    assert model.constants["curved"]


@pytest.mark.parametrize("element", ["plate48", "triangle27"])
def test_sze_strip_load_history(element):
    """Sze, Liu & Lo (2004) 3.1: a 10 x 1 x 0.1 strip, clamped, under end shear up to P = 4.

    The shear is a dead edge load P / b on the free edge (``edge_loads``).  Each level
    starts from the previous equilibrium.
    """
    path = Path(__file__).parent / "data" / "sze2004_strip.csv"
    table = np.loadtxt(path, delimiter=",", comments="#")
    model = am.rectangular_plate(element, length=10.0, width=1.0, thickness=0.1, nx=16,
                                 ny=2, youngs_modulus=1.2e6, poisson_ratio=0.0, density=1.0,
                                 supports={"left": "clamped"})
    q = None
    for fraction, minus_u, w in table[1::2]:
        st = am.solve_static(model, edge_loads={"right": (0.0, 0.0, 4.0 * fraction)},
                             q_start=q, n_increments=2)
        assert st.success, st.message
        q = st.q
        # the bars: 1 % of w_tip and 2 % of u_tip over the history; measured
        # within 0.06 % (w) and 0.17 % (u) (16 x 2 plate48 against the paper's 16 x 1
        # shells), 0.11 % and 0.15 % (16 x 2 cells of two Specht triangles; BCIZ: 0.19 %
        # and 0.33 %)
        assert st.tip[2] == pytest.approx(w, rel=1e-2)
        assert 10.0 - st.tip[0] == pytest.approx(minus_u, rel=2e-2)


def test_follower_pressure_equals_the_dead_load_in_the_linear_limit():
    model = square(8, {e: "clamped" for e in EDGES})
    dead = am.solve_static(model, distributed=(0.0, 0.0, -1000.0))
    follower = am.solve_static(model, pressure=-1000.0)
    assert follower.success, follower.message
    # w/h = 7e-3: the normal tilts by ~1e-4 rad, the pressure's in-plane part is second
    # order; measured 3e-9 relative
    assert follower.positions[40, 2] == pytest.approx(dead.positions[40, 2], rel=1e-6)
    # the load stiffness is in the tangent: Newton converges as for the dead load
    assert follower.iterations <= dead.iterations + 1
    with pytest.raises(ValueError, match="pressure"):
        am.solve_static(model, pressure=float("nan"))
