"""Per-component supports (``am.Fixed``) and the reactions of ``solve_static`` (issue 6).

References: the simply supported Euler-Bernoulli beam under a uniform load q,
midspan deflection ``5 q L^4 / (384 EI)`` and support forces ``q L / 2`` (e.g.
Roark, Table 8.1); the bar under an axial end force, stretch ``P L / EA`` (the
elastic-line strain is exactly ``N / EA``); the cantilever under a tip force,
root force ``-P`` and moment ``P x_tip``.  Cubic Hermite elements reproduce the
linear beam's nodal values exactly, so the differences are the beam's
nonlinearity (of relative size ``(w / L)^2``) and the Newton tolerance.
"""
import numpy as np
import pytest

import ancf_model as am

STEEL = dict(youngs_modulus=2.07e11, density=7800.0, area=0.01, second_moment=0.1**4 / 12)
EI = STEEL["youngs_modulus"] * STEEL["second_moment"]
EA = STEEL["youngs_modulus"] * STEEL["area"]
LENGTH, N = 2.0, 8


def simply_supported(tip=None, **kw):
    """Pinned at the root, a roller in y (``Fixed(position="y")``) at the tip."""
    tip = am.Fixed(position="y") if tip is None else tip
    return am.straight_beam("beam2d", length=LENGTH, n_elements=N, root="pinned",
                            supports={"tip": tip}, **STEEL, **kw)


def uniform_load(w_over_l=1e-5):
    """The load per length q [N/m] of a midspan deflection w = w_over_l L."""
    return w_over_l * LENGTH * 384 * EI / (5 * LENGTH**4)


def test_simply_supported_midspan_deflection_and_reactions():
    q = uniform_load()
    st = am.solve_static(simply_supported(), distributed=(0.0, -q))
    assert st.success, st.message
    w = 5 * q * LENGTH**4 / (384 * EI)
    # nodal exactness of Hermite elements; the rest is the (w/L)^2 = 1e-10 nonlinearity
    # and the Newton tolerance (1e-10 of the load): measured 5e-10 relative
    assert -st.positions[N // 2][1] == pytest.approx(w, rel=1e-8)
    forces = st.reactions
    # the support forces q L / 2 each (symmetry); by the balance of the discrete model
    # they are off by at most the free coordinates' residuals (measured 3e-9 q L each)
    assert st.residual < 1e-8 * q * LENGTH  # so that the bounds below say something
    bound = st.residual * (N + 1)
    np.testing.assert_allclose(forces[[0, -1], 1], q * LENGTH / 2, rtol=0, atol=bound)
    assert forces[-1][0] == 0.0  # a roller carries no force along x, by construction
    # no membrane force: the roller lets the beam shorten; the pin's x force balances
    # only the free residuals (measured 9e-10 q L)
    assert abs(forces[0][0]) <= bound
    assert not np.any(forces[1:-1]) and not np.any(st.reaction_moments)  # pins, rollers


def test_global_equilibrium_of_the_simply_supported_beam():
    """Sum of reactions + loads = 0, and so is their moment about the origin (the
    generalized load acts on positions and slopes: moment r x F + r' x F')."""
    q = uniform_load(1e-3)  # w = 1e-3 L: visibly deformed
    model = simply_supported()
    st = am.solve_static(model, distributed=(0.0, -q))
    assert st.success, st.message
    load = am.Loading(model, distributed=(0.0, -q)).line_force
    pos_f, slo_f = model.nodal(load)
    total = st.reactions.sum(axis=0) + pos_f.sum(axis=0)
    # the internal forces cancel exactly in sum and moment (translation and rotation
    # invariance); left is the residual of the free coordinates, at most st.residual
    # each (measured 1.5e-9 q L: the step criterion stops Newton on the stiff axial DOFs)
    assert st.residual < 1e-8 * q * LENGTH
    np.testing.assert_allclose(total, 0.0, atol=model.n_dof * st.residual)
    cross = lambda a, b: a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]  # noqa: E731
    moment = np.sum(cross(st.positions, st.reactions + pos_f) + cross(st.slopes, slo_f))
    # lever arms up to L (positions) and 1 (slopes)
    assert abs(moment + st.reaction_moments.sum()) < model.n_dof * st.residual * LENGTH


def test_a_roller_lets_the_beam_stretch():
    """Axial force P at the roller: stretch P L / EA, no axial reaction at the roller."""
    p = 1e-4 * EA
    st = am.solve_static(simply_supported(), forces={-1: (p, 0.0)})
    assert st.success, st.message
    # the elastic-line strain is N / EA exactly: Newton tolerance 1e-10 of L
    assert st.tip[0] - LENGTH == pytest.approx(p * LENGTH / EA, rel=1e-8)
    # the pin balances P up to the free coordinates' residuals (measured 1e-16 P)
    np.testing.assert_allclose(st.reactions[0], (-p, 0.0), rtol=0, atol=(N + 1) * st.residual)
    assert st.reactions[-1][0] == 0.0
    pinned = am.solve_static(simply_supported(tip="pinned"), forces={-1: (p, 0.0)})
    np.testing.assert_allclose(pinned.tip, (LENGTH, 0.0), atol=1e-12)  # held by a pin


def test_cantilever_root_force_and_moment():
    """Tip force P down: root force (0, P) and moment P x_tip ~ P L (counter-clockwise)."""
    model = am.straight_beam("beam2d", length=LENGTH, n_elements=N, **STEEL)
    p = 1e-5 * 3 * EI / LENGTH**2  # w = 1e-5 L: linear
    st = am.solve_static(model, forces={-1: (0.0, -p)})
    assert st.success, st.message
    # round-off of the axial forces, EA eps = 5e-7 N per coordinate, bounds the residual
    # (measured 2.5e-7 P = 3e-6 N), so that the bounds below say something
    assert st.residual < 1e-6 * p
    # the exact balance of the discrete model, up to the free coordinates' residuals
    # (measured 6e-10 P: the step criterion stops Newton on the stiff axial DOFs)
    np.testing.assert_allclose(st.reactions[0], (0.0, p), rtol=0, atol=(N + 1) * st.residual)
    # the moment balance: residuals times lever arms up to L (measured 6e-11 relative)
    moment_bound = 2 * (N + 1) * st.residual * LENGTH
    assert st.reaction_moments[0] == pytest.approx(p * st.tip[0], abs=moment_bound)
    # the lever arm differs from L by the shortening, (w/L)^2 L = 1e-10 L
    assert st.reaction_moments[0] == pytest.approx(p * LENGTH, abs=moment_bound + 1e-9 * p * LENGTH)
    assert not np.any(st.reactions[1:]) and not np.any(st.reaction_moments[1:])


def test_clamp_written_per_component_is_the_clamp():
    """On a beam along x, ``Fixed(position="xy", slope="y")`` holds the same
    coordinates as ``"clamped"`` (slope direction fixed, its length free)."""
    q = uniform_load(1e-3)
    results = []
    for root in ("clamped", am.Fixed(position="xy", slope="y")):
        model = am.straight_beam("beam2d", length=LENGTH, n_elements=N, root="free",
                                 supports={0: root}, **STEEL)
        results.append(am.solve_static(model, distributed=(0.0, -q), forces={-1: (1e3, 0)}))
        assert results[-1].success, results[-1].message
    a, b = results
    # one equilibrium on two numberings of the same free coordinates: round-off
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-13 * LENGTH)
    np.testing.assert_allclose(b.reactions, a.reactions, rtol=0, atol=1e-9 * q * LENGTH)
    np.testing.assert_allclose(b.reaction_moments, a.reaction_moments, rtol=0,
                               atol=1e-9 * q * LENGTH**2)
    assert b.reaction_moments[0] == pytest.approx(q * LENGTH**2 / 2, rel=1e-3)


def test_roller_in_dynamics_has_no_force_along_its_track():
    integ = am.GeneralizedAlpha(simply_supported(), h_max=1e-4, gravity=(0.0, -9.81))
    assert integ.step_to(2e-3), integ.message
    forces = integ.reaction()
    assert forces[-1][0] == 0.0 and forces[-1][1] > 0.0
    assert integ.positions()[-1][1] == 0.0 and integ.positions()[-1][0] != LENGTH


def test_fixed_in_3d_and_by_node_set():
    model = am.straight_beam("beam3d", length=LENGTH, n_elements=4, root="pinned",
                             supports={"tip": am.Fixed(position="yz")}, **STEEL)
    assert dict(model.supports)[4] == am.Fixed(position="yz")
    assert "4: Fixed(position='yz')" in repr(model)
    st = am.solve_static(model, gravity=(0.0, 0.0, -9.81))
    assert st.success, st.message
    # both ends carry half the weight: Newton tolerance of the load
    weight = model.mass * 9.81
    np.testing.assert_allclose(st.reactions[[0, -1], 2], weight / 2, rtol=1e-8)


def test_fixed_validation():
    with pytest.raises(ValueError, match=r"Fixed: position must be a string of distinct "
                                         r"axes from 'xyz'"):
        am.Fixed(position="w")
    with pytest.raises(ValueError, match="Fixed: slope must be a string"):
        am.Fixed(slope=(1,))
    with pytest.raises(ValueError, match="distinct"):
        am.Fixed(position="yy")
    with pytest.raises(ValueError, match="give the held components"):
        am.Fixed()
    with pytest.raises(ValueError, match=r"Fixed: position axes must be from 'xy' in 2D"):
        simply_supported(tip=am.Fixed(position="z"))
    with pytest.raises(ValueError, match="an ancf_model.Fixed or an ancf_model.Prescribed"):
        simply_supported(tip="roller")
