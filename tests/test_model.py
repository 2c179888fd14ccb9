"""The Model object: its short repr and the ``supports=`` argument."""
import warnings

import numpy as np
import pytest

import ancf_model as am

STEEL = dict(youngs_modulus=2.07e11, density=7800.0, area=0.01, second_moment=0.1**4 / 12)


def test_repr_is_one_short_line_with_the_essentials():
    model = am.straight_beam("beam2d", length=2.0, n_elements=16, **STEEL)
    text = repr(model)
    # was 128 KB (every array) before issue 6; one line of about 170 characters now
    assert len(text) < 300 and "\n" not in text
    for part in ("Model(beam2d", "elastic-line", "16 elements", "17 nodes", "68 DOF (65 free)",  # clamped: r fixed, slope length free
                 "L=2 m", "E=2.07e+11 Pa", "rho=7800 kg/m^3", "A=0.01 m^2", "I=8.33e-06 m^4",
                 "supports={0: 'clamped'})"):
        assert part in text, (part, text)
    assert "damping" not in text and str(model) == text


def test_repr_names_damping_curvature_and_extra_supports():
    th = np.linspace(0.0, 1.0, 5)
    pos = np.stack((np.sin(th), 1.0 - np.cos(th), 0.0 * th), axis=1)
    slo = np.stack((np.cos(th), np.sin(th), 0.0 * th), axis=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", am.CurvedReferenceWarning)
        model = am.beam_from_nodes("beam3d", pos, slo, damping=1e-3, root="pinned",
                                   supports={-1: "pinned"}, strain="green", **STEEL)
    text = repr(model)
    assert text.startswith("Model(beam3d, green, curved, 4 elements, 5 nodes, 30 DOF (24 free)")
    assert "damping=0.001 s" in text and "supports={0: 'pinned', 4: 'pinned'})" in text


def test_pinned_tip_support_gives_the_propped_cantilever():
    """Clamped at x = 0, pinned at x = L (supports={-1: "pinned"}), point load P at
    L/2: w(L/2) = 7 P L^3 / (768 EI) (Euler-Bernoulli; e.g. Roark, Table 8.1)."""
    length, n = 2.0, 8
    model = am.straight_beam("beam2d", length=length, n_elements=n, supports={-1: "pinned"},
                             **STEEL)
    ei = STEEL["youngs_modulus"] * STEEL["second_moment"]
    load = 1e-5 * 768 * ei / (7 * length**2)  # w = 1e-5 L: linear
    st = am.solve_static(model, forces={n // 2: (0.0, -load)})
    assert st.success, st.message
    np.testing.assert_array_equal(st.tip, (length, 0.0))  # the prop holds the tip
    # cubic Hermite elements give the exact nodal values of the piecewise-cubic
    # linear solution; what is left is the membrane stiffening of a beam whose ends
    # cannot approach, ~(w / r)^2 = 5e-7 for the radius of gyration r = 0.029 m,
    # and the axial coupling: 1e-5
    w_mid = -st.positions[n // 2, 1]
    assert w_mid == pytest.approx(7 * load * length**3 / (768 * ei), rel=1e-5)
    # without the prop it is a cantilever: w(L/2) = P (L/2)^3 / (3 EI)
    free = am.solve_static(am.straight_beam("beam2d", length=length, n_elements=n, **STEEL),
                           forces={n // 2: (0.0, -load)})
    assert -free.positions[n // 2, 1] == pytest.approx(load * length**3 / (24 * ei), rel=1e-5)


def test_supports_validation_names_node_and_kind():
    with pytest.raises(ValueError, match="support at node -1 must be one of"):
        am.straight_beam("beam2d", length=1.0, n_elements=2, supports={-1: "welded"}, **STEEL)
    with pytest.raises(ValueError, match=r"support node index must be an integer in \[-3, 2\]"):
        am.straight_beam("beam2d", length=1.0, n_elements=2, supports={5: "pinned"}, **STEEL)


def test_supports_by_node_set_name():
    """``supports={"tip": kind}`` names the mesh's node set; a node index overrides it."""
    kw = dict(length=1.0, n_elements=4, **STEEL)
    by_index = am.straight_beam("beam2d", supports={-1: "pinned"}, **kw)
    by_name = am.straight_beam("beam2d", supports={"tip": "pinned"}, **kw)
    assert by_name.supports == by_index.supports == ((0, "clamped"), (4, "pinned"))
    both = am.straight_beam("beam2d", supports={"tip": "pinned", 4: "clamped", "root": "free"},
                            **kw)
    assert both.supports == ((0, "free"), (4, "clamped"))
    # a renumbered beam: the set finds the tip wherever it is numbered
    pos = np.stack((np.linspace(0.0, 1.0, 5), np.zeros(5)), axis=1)[[2, 0, 4, 1, 3]]
    conn = np.array([[1, 3], [3, 0], [0, 4], [4, 2]])  # the chain 1-3-0-4-2
    shuffled = am.beam_from_nodes("beam2d", pos, np.tile((1.0, 0.0), (5, 1)), connectivity=conn,
                                  supports={"tip": "pinned"}, **STEEL)
    assert dict(shuffled.supports) == {1: "clamped", 2: "pinned"}
    drive = am.Prescribed(position=lambda t: (1.0, 0.0))
    assert dict(am.straight_beam("beam2d", supports={"tip": drive}, **kw).supports)[4] is drive
    with pytest.raises(ValueError, match=r"node set must be one of \['root', 'tip'\], got 'end'"):
        am.straight_beam("beam2d", supports={"end": "pinned"}, **kw)
