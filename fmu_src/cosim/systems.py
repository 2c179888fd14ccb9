"""The project's coupled systems: each as FMUs to co-simulate and as one library model.

* :class:`CartBeam`: a ``Cart`` on a horizontal rail carrying a pinned beam
  (``AncfBeam2DCarried``) released from the horizontal under gravity; the cart's
  position, velocity and acceleration drive the beam's root, the beam's root reaction
  pushes the cart.  Monolithic twin: the beam with a point mass (the cart) at its root,
  held vertically by the rail (``Fixed(position="y")``).
* :class:`SpringPendulum`: the same beam hanging from a ``MassSpringDamper`` that moves
  vertically (its ``x`` is the root's ``y``; the beam's ``root.F_y`` enters with the
  factor -1).  Twin: a point mass at the root on a spring and damper to the anchor, held
  horizontally (``Fixed(position="x")``).
* :class:`PdTip`: a clamped beam (``AncfBeam2D``) whose tip two ``PDController`` s pull
  to a set point (x and y); the controllers' forces depend directly on their inputs.
  Twin: a linear spring with a parallel damper at the tip (relaxed in the reference
  configuration) plus the constant force ``k_p`` (set point - reference tip): the two
  controllers' law exactly.

Each has ``system(fmus)`` (a :class:`~.system.System`; ``fmus`` from :func:`build_fmus`),
``monolithic(times)`` (the observed quantities of the library model at ``times``, same
internal step as the FMUs) and ``observed``, the keys both give.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .system import Component, Connection, System

#: the FMU's default beam: the very flexible pendulum (m = 11.97 kg)
PENDULUM = dict(length=1.2, area=0.0018, second_moment=1.215e-8, youngs_modulus=0.7e6,
                density=5540.0)


def build_fmus(folder, n_elements: int = 8, binary: str = "auto") -> dict:
    """Build the FMUs of the systems into ``folder``: ``{identifier: path}``."""
    import build_fmu

    folder = Path(folder)
    paths = {name: build_fmu.build_companion(name, folder, binary)
             for name in ("Cart", "MassSpringDamper", "PDController")}
    paths["AncfBeam2D"] = build_fmu.build("beam2d", n_elements, folder, binary)
    paths["AncfBeam2DCarried"] = build_fmu.build("beam2d", n_elements, folder, binary,
                                                 root="prescribed")
    return paths


def _beam_fmu(fmus: dict, name: str, n_elements: int) -> Path:
    """``fmus[name]``, checked to be a beam of ``n_elements`` (the monolithic twin's)."""
    from fmpy import read_model_description

    path = Path(fmus[name])
    built = next(v.start for v in read_model_description(str(path)).modelVariables
                 if v.name == "n_elements")
    if int(built) != n_elements:
        raise ValueError(f"{path.name} has {built} elements, the system {n_elements}")
    return path


def convergence(spec, fmus: dict, algorithm: str, inputs: str, steps, *,
                output_interval: float, rtol: float = 1e-8, reference=None) -> dict:
    """Errors of a scheme against the monolithic twin for each communication step.

    Parameters
    ----------
    spec : CartBeam, SpringPendulum or PdTip
    fmus : dict
        :func:`build_fmus` of the spec's number of elements.
    algorithm, inputs : str
        As for :func:`fmu_src.cosim.simulate`.
    steps : sequence of float
        Communication steps [s], each dividing ``output_interval``.
    output_interval : float
        Where the results are compared [s]; ``spec.stop_time`` a multiple of it.
    rtol : float
        Coupling tolerance of the iterative scheme.
    reference : dict, optional
        ``spec.monolithic`` at the output times (computed if not given).

    Returns
    -------
    dict
        ``steps``, ``errors`` (largest difference over the observed quantities and
        output times [m]), ``order`` (slope of log error over log step, least
        squares), ``iterations`` (doStep rounds per step) and ``reference``.
    """
    from .master import simulate

    n = round(spec.stop_time / output_interval)
    times = output_interval * np.arange(n + 1)
    reference = spec.monolithic(times) if reference is None else reference
    errors, iterations = [], []
    system = spec.system(fmus)
    for h in steps:
        run = simulate(system, algorithm, inputs, step_size=h,
                       output_interval=output_interval, rtol=rtol)
        if not run.success:
            raise RuntimeError(f"{algorithm}/{inputs} at h = {h}: {run.message}")
        errors.append(max(float(np.max(np.abs(run[k] - reference[k])))
                          for k in spec.observed))
        iterations.append(run.stats["iterations"] / run.stats["steps"])
    order = float(np.polyfit(np.log(steps), np.log(errors), 1)[0])
    return {"steps": list(steps), "errors": errors, "order": order,
            "iterations": iterations, "reference": reference}


def _integrate(spec, model, times, observe, forces=None) -> dict:
    """Run ``model`` with the spec's generalized-alpha settings and gravity, and
    ``observe(integ)`` at ``times``."""
    import ancf_model as am

    integ = am.GeneralizedAlpha(model, h_max=spec.max_internal_step, rho_inf=spec.rho_inf,
                                gravity=(0.0, spec.gravity), forces=forces)
    rows = []
    for t in times:
        if t > integ.t and not integ.step_to(float(t)):
            raise RuntimeError(f"the monolithic model failed at t = {t}: {integ.message}")
        rows.append(observe(integ))
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def _tip(model, integ, prefix="beam.tip") -> dict:
    x, y = integ.positions()[model.tip_node]
    return {f"{prefix}.x": x, f"{prefix}.y": y}


@dataclass(frozen=True)
class _Coupled:
    """What every system has: its beam (``straight_beam`` keywords, the FMU's parameter
    names), gravity [m/s^2] along y, the beam's integrator settings, the experiment."""

    n_elements: int = 4
    beam: dict = field(default_factory=lambda: dict(PENDULUM))
    gravity: float = -9.81
    max_internal_step: float = 1e-4
    rho_inf: float = 1.0
    stop_time: float = 0.5
    step_size: float = 1e-3

    def _beam_start(self, support: int) -> dict:
        """The beam FMU's start values."""
        return dict(self.beam, support=support, gravity_y=self.gravity,
                    max_internal_step=self.max_internal_step, rho_inf=self.rho_inf)


@dataclass(frozen=True)
class CartBeam(_Coupled):
    """A cart [kg] on a rail carrying a pinned beam (module docstring).

    The default beam is the FMU's very flexible pendulum with Kelvin-Voigt damping of
    20 ms: undamped, its motion over 2 s is so sensitive to small differences that the
    masters did not converge towards the monolithic path at 2, 1 and 0.5 ms; damped,
    the errors fall with the step (README, "Coupled systems").
    """

    n_elements: int = 8
    cart_mass: float = 10.0
    beam: dict = field(default_factory=lambda: dict(PENDULUM, damping=0.02))
    stop_time: float = 2.0
    observed = ("cart.x", "beam.tip.x", "beam.tip.y")

    def system(self, fmus: dict) -> System:
        beam = self._beam_start(1)
        links = [Connection(f"cart.{a}", f"beam.root.{a}", sample="start")
                 for a in ("x", "y", "v_x", "v_y")]
        links += [Connection(f"cart.{a}", f"beam.root.{a}", sample="mean")
                  for a in ("a_x", "a_y")]
        links.append(Connection("beam.root.F_x", "cart.reaction.F_x"))
        return System("CartBeam", [Component("cart", fmus["Cart"], {"mass": self.cart_mass}),
                                   Component("beam", _beam_fmu(fmus, "AncfBeam2DCarried",
                                                               self.n_elements), beam)],
                      links, stop_time=self.stop_time, step_size=self.step_size,
                      description="A cart on a rail carrying a pinned flexible beam "
                                  "(ANCF), released from the horizontal under gravity")

    def monolithic(self, times) -> dict:
        import ancf_model as am

        model = am.straight_beam("beam2d", n_elements=self.n_elements, root="pinned",
                                 supports={"root": am.Fixed(position="y")},
                                 attachments=[am.PointMass("root", self.cart_mass)],
                                 **self.beam)

        def observe(integ):
            return {"cart.x": integ.positions()[model.root_node][0], **_tip(model, integ)}

        return _integrate(self, model, times, observe)


@dataclass(frozen=True)
class SpringPendulum(_Coupled):
    """A pinned beam hanging from a mass [kg] on a vertical spring [N/m] and damper."""

    mass: float = 5.0
    stiffness: float = 2000.0
    damping: float = 5.0
    observed = ("spring.x", "beam.tip.x", "beam.tip.y")

    def system(self, fmus: dict) -> System:
        beam = self._beam_start(1)
        # the spring's anchor at the origin; the mass's weight m g as a shift of the rest
        spring = {"mass": self.mass, "stiffness": self.stiffness, "damping": self.damping,
                  "rest": self.mass * self.gravity / self.stiffness}
        links = [Connection("spring.x", "beam.root.y", sample="start"),
                 Connection("spring.v_x", "beam.root.v_y", sample="start"),
                 Connection("spring.a_x", "beam.root.a_y", sample="mean"),
                 Connection("beam.root.F_y", "spring.F_x", factor=-1.0)]
        return System("SpringPendulum",
                      [Component("spring", fmus["MassSpringDamper"], spring),
                       Component("beam", _beam_fmu(fmus, "AncfBeam2DCarried",
                                                   self.n_elements), beam)],
                      links, stop_time=self.stop_time, step_size=self.step_size,
                      description="A flexible beam hanging from a mass on a vertical "
                                  "spring and damper")

    def monolithic(self, times) -> dict:
        import ancf_model as am

        model = am.straight_beam(
            "beam2d", n_elements=self.n_elements, root="pinned",
            supports={"root": am.Fixed(position="x")},
            attachments=[am.PointMass("root", self.mass),
                         am.Spring("root", self.stiffness, self.damping)], **self.beam)

        def observe(integ):
            return {"spring.x": integ.positions()[model.root_node][1], **_tip(model, integ)}

        return _integrate(self, model, times, observe)


@dataclass(frozen=True)
class PdTip(_Coupled):
    """A clamped beam whose tip PD controllers [N/m, N s/m] pull to ``target`` [m].

    The default beam is stiffer than the pendulum (E = 2e10 Pa: it sags ~0.1 m under its
    weight) and damped (Kelvin-Voigt 2 ms: the controllers' velocity feedback would
    otherwise ring its higher modes).
    """

    kp: float = 200.0
    kd: float = 20.0
    target: tuple = (1.15, 0.1)
    beam: dict = field(default_factory=lambda: dict(PENDULUM, youngs_modulus=2e10,
                                                    damping=2e-3))
    observed = ("beam.tip.x", "beam.tip.y")

    def system(self, fmus: dict) -> System:
        beam = self._beam_start(2)
        parts = [Component("beam", _beam_fmu(fmus, "AncfBeam2D", self.n_elements), beam)]
        links = []
        for axis, goal in zip("xy", self.target):
            parts.append(Component(f"pd_{axis}", fmus["PDController"],
                                   {"kp": self.kp, "kd": self.kd, "set_point": goal}))
            links += [Connection(f"beam.tip.{axis}", f"pd_{axis}.position"),
                      Connection(f"beam.tip.v_{axis}", f"pd_{axis}.velocity"),
                      Connection(f"pd_{axis}.F", f"beam.tip.F_{axis}")]
        return System("PdTip", parts, links, stop_time=self.stop_time,
                      step_size=self.step_size,
                      description="A clamped flexible beam whose tip two PD controllers "
                                  "pull to a set point")

    def monolithic(self, times) -> dict:
        import ancf_model as am

        # a linear spring is relaxed in the reference configuration: its pull towards
        # the set point is the constant force k_p (target - reference tip)
        model = am.straight_beam("beam2d", n_elements=self.n_elements, root="clamped",
                                 attachments=[am.Spring("tip", self.kp, self.kd)],
                                 **self.beam)
        pull = self.kp * (np.asarray(self.target) - model.mesh.positions[model.tip_node])
        return _integrate(self, model, times, lambda integ: _tip(model, integ),
                          forces={model.tip_node: pull})
