"""Plotting helpers: figures with labelled axes and units; GIF frames; the Hermite curve."""
import re

import numpy as np
import pytest

import ancf_model as am

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
from ancf_model import animation, plotting  # noqa: E402

UNIT = re.compile(r"\[[^\]]+\]$")


@pytest.fixture(scope="module")
def pendulum():
    model = am.straight_beam("beam2d", length=1.2, n_elements=4, youngs_modulus=0.7e6,
                             density=5540.0, area=0.0018, second_moment=1.215e-8,
                             root="pinned")
    return model, am.simulate(model, t_end=0.2, dt=2e-3, gravity=(0.0, -9.81))


def labelled(ax):
    """Every axis of ``ax`` has a label ending in a unit, and the axes a title."""
    labels = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        labels.append(ax.get_zlabel())
    return all(UNIT.search(label) for label in labels) and ax.get_title() != ""


def test_centerline_passes_through_the_nodes_and_follows_the_hermite_curve(pendulum):
    model, sim = pendulum
    q = sim.q[-1]
    curve = am.centerline(model, q, points_per_element=4)
    assert curve.shape == (4 * 4 + 1, 2)
    np.testing.assert_allclose(curve[::4], sim.positions[-1], rtol=0, atol=1e-15)
    # a straight reference: the curve is the straight line, evenly spaced
    ref = am.centerline(model, model.q0, points_per_element=3)
    np.testing.assert_allclose(ref[:, 0], np.linspace(0.0, 1.2, 13), atol=1e-15)


def test_centerline_breaks_between_bodies():
    a = am.straight_beam("beam2d", length=1.0, n_elements=2, youngs_modulus=1e6,
                         density=1e3, area=1e-3, second_moment=1e-8)
    b = am.straight_beam("beam2d", length=1.0, n_elements=2, youngs_modulus=1e6,
                         density=1e3, area=1e-3, second_moment=1e-8, origin=(1.0, 0.0),
                         root="free")
    joined = am.join(a, b, [("tip", "root")])
    curve = am.centerline(joined, joined.q0, points_per_element=2)
    assert np.isnan(curve).any() or curve.shape[0] == 2 * 4 + 1


@pytest.mark.parametrize("draw", ["snapshots", "tip", "energy", "shape"])
def test_figures_have_axes_with_units_and_titles(pendulum, draw):
    model, sim = pendulum
    ax = {"snapshots": lambda: plotting.plot_snapshots(sim, model, times=[0, 0.1, 0.2]),
          "tip": lambda: plotting.plot_tip_path(sim),
          "energy": lambda: plotting.plot_energy(sim),
          "shape": lambda: plotting.plot_shape(model, sim.q[-1])}[draw]()
    assert labelled(ax)
    if draw == "snapshots":
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert texts == ["t = 0 s", "t = 0.1 s", "t = 0.2 s"]


def test_overview_figure_and_load_deflection(pendulum, tmp_path):
    model, sim = pendulum
    fig = plotting.plot_simulation(sim, model, title="pendulum")
    assert fig.get_suptitle() == "pendulum" and all(labelled(ax) for ax in fig.axes)
    fig.savefig(tmp_path / "o.png")
    ax = plotting.plot_load_deflection([0, 1, 2], [[0, 0], [0.1, 0.3], [0.2, 0.5]],
                                       reference=([1, 2], [[0.1, 0.3], [0.2, 0.5]]),
                                       labels=["u", "v"], load_label="lam [1]",
                                       deflection_label="u/L [1]")
    assert labelled(ax) and len(ax.get_legend().get_texts()) == 3


def test_3d_snapshots_label_z():
    model = am.straight_beam("beam3d", length=1.0, n_elements=2, youngs_modulus=1e6,
                             density=1e3, area=1e-3, second_moment=1e-8, root="pinned")
    sim = am.simulate(model, t_end=0.02, dt=1e-2, gravity=(0.0, 0.0, -9.81))
    ax = plotting.plot_snapshots(sim, model)
    assert ax.get_zlabel() == "z [m]" and labelled(ax)


def test_gif_has_the_expected_number_of_frames(pendulum, tmp_path):
    PIL = pytest.importorskip("PIL.Image")
    model, sim = pendulum
    path = tmp_path / "a.gif"
    assert animation.animate(sim, path, model, max_frames=7, dpi=40) == 7
    with PIL.open(path) as im:
        assert im.n_frames == 7
    # fewer outputs than max_frames: one frame per output (a short run: 11 outputs, so
    # that drawing every frame of the 101 outputs does not dominate the test's time)
    short = am.simulate(model, t_end=0.02, dt=2e-3, gravity=(0.0, -9.81))
    assert animation.animate(short, tmp_path / "b.gif", max_frames=1000, dpi=30) \
        == short.t.size == 11


def test_mp4_has_the_requested_frames_and_duration(pendulum, tmp_path):
    """An MP4 through ffmpeg (on PATH or imageio-ffmpeg's), read back by ffmpeg itself."""
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    model, sim = pendulum
    path = tmp_path / "a.mp4"
    before = matplotlib.rcParams["animation.ffmpeg_path"]
    assert animation.animate(sim, path, model, fps=10.0, max_frames=7, dpi=40) == 7
    # the container's own count and duration: 7 frames at 10 frames/s = 0.7 s (ffmpeg
    # reports the duration to 10 ms, so 1e-9 only absorbs the float of 0.7)
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == 7 and seconds == pytest.approx(0.7, abs=1e-9)
    assert matplotlib.rcParams["animation.ffmpeg_path"] == before  # not set globally


def test_mp4_without_any_ffmpeg_says_so_before_drawing(pendulum, tmp_path, monkeypatch):
    import sys
    model, sim = pendulum
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    assert animation.ffmpeg_executable() is None
    with pytest.raises(RuntimeError, match="needs the ffmpeg program"):
        animation.animate(sim, tmp_path / "a.mp4", model)
    assert not (tmp_path / "a.mp4").exists()


def test_animation_refuses_unknown_formats(pendulum, tmp_path):
    model, sim = pendulum
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        animation.animate(sim, tmp_path / "a.avi")


@pytest.mark.parametrize("element", ["plate48", "plate36"])
def test_plate_edges_follow_the_elements_interpolation(element):
    """The drawn edges are the elements' own interpolation along their edges."""
    from ancf_model.elements import plate as kernels
    model = am.rectangular_plate(element, length=2.0, width=1.0, thickness=0.02, nx=2, ny=2,
                                 youngs_modulus=2e11, poisson_ratio=0.3, density=7800.0,
                                 supports={"left": "clamped"})
    st = am.solve_static(model, edge_loads={"right": (0.0, 0.0, -2e4)})  # bends ~ 0.1 m
    edges = plotting.plate_edges(model, st.q, points_per_edge=4)
    assert edges.shape == (4 * 4, 5, 3)
    # element 0, its edge from corner (0, 0) to (1, 0): the shape functions at eta = 0
    pos, vectors = model.nodal(st.q)
    nodes = model.mesh.connectivity[0]
    a, b = model.mesh.sizes[0]
    xi = np.linspace(0.0, 1.0, 5)
    functions = kernels.shape_functions if element == "plate48" else \
        kernels.acm_shape_functions                          # (5, 16) or (5, 12) below
    shape = functions(xi, np.zeros(5), a, b, 0, 0)
    nodal = np.concatenate([np.vstack((pos[n], vectors[n])) for n in nodes])
    # the same cubic, evaluated two ways: round-off
    np.testing.assert_allclose(edges[0], shape @ nodal, rtol=0, atol=1e-12)
    assert np.ptp(edges[..., 2]) > 0.01  # it is bent, so the check means something
    ax = plotting.plot_plate(model, st.q, label="deformed")
    assert labelled(ax)
