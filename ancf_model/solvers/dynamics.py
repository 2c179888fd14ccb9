"""Implicit generalized-alpha time integration (Chung & Hulbert 1993).

Chung & Hulbert, J. Appl. Mech. 60 (1993) 371-375, doi:10.1115/1.2900803.
Balance at the intermediate time ``t_{n+1-alpha_f}``::

    M a_{n+1-alpha_m} + Q_int(q_{n+1-alpha_f}, v_{n+1-alpha_f}) = Q_ext(t_{n+1-alpha_f})

with ``x_{n+1-alpha} = (1 - alpha) x_{n+1} + alpha x_n``, Newmark updates
and, for the spectral radius ``rho_inf`` in [0, 1]::

    alpha_m = (2 rho - 1) / (rho + 1),  alpha_f = rho / (rho + 1),
    gamma = 1/2 - alpha_m + alpha_f,    beta = (1 - alpha_m + alpha_f)**2 / 4.

``rho_inf = 1`` gives ``alpha_m = alpha_f = 1/2, gamma = 1/2, beta = 1/4``:
no numerical dissipation; the discrete energy balance then equals the
continuous one up to the midpoint-rule error of the elastic forces.

Nonlinear solve: modified Newton on ``q_{n+1}``.  The iteration matrix
``S = (1-alpha_m)/((1-alpha_f) beta h^2) M + K - K_L + gamma/(beta h) C`` is
factored (banded Cholesky, or sparse LU for wide bands: see
:mod:`ancf_model.solvers.linear`) and reused across iterations and steps; it is
refactored when the step size changes, when the held ``q``-dependent loads
change (``set_loads(pressure=...)``) or convergence slows.  ``K_L`` is the
symmetric part of the load stiffness ``dQ_ext/dq`` of the held ``q``-dependent
loads (follower pressure, edge moments, constant torques:
:meth:`ancf_model.loads.Loading.held_dependent`), as in the static tangent; the
factorizations are symmetric, and the skew part, which only slows the
contraction, is left out.  The
predictor extrapolates with constant acceleration.  A step whose Newton
iteration fails is solved once more by Newton's method (refactored at every
iterate) from ``q_{n+1} = q_n`` (the restart of
:meth:`GeneralizedAlpha._halve`: a constant-acceleration predictor far from
the solution and a tangent far from the solution's, as in large
quasi-static steps, are the usual cause), then halved (``max_halvings``
times) before failure is reported as a status.
"""
import logging
import math

import numpy as np

from .. import constraints, jit as jit_mod, system
from ..loads import Loading
from ..state import State
from ..validation import count, finite_array, positive
from . import linear, timegrid
from .alpha_step import REFACTOR_RATE, AlphaStep, coefficients
from .readout import StateAccess

# coefficients and REFACTOR_RATE live with the step (alpha_step) and are public here too
__all__ = ["GeneralizedAlpha", "REFACTOR_RATE", "coefficients"]

logger = logging.getLogger(__name__)


class GeneralizedAlpha(AlphaStep, StateAccess):
    """Generalized-alpha stepper in the style of scipy's ``OdeSolver``.

    Parameters
    ----------
    model : Model
        Its supports may prescribe motion (:mod:`ancf_model.constraints`):
        the driven coordinates follow their functions of time exactly, and
        their velocity and acceleration enter the balance.
    h_max : float
        Largest internal step [s], > 0 (default 1e-4).
    rho_inf : float
        Spectral radius at infinite frequency [1], in [0, 1]; 1 (default) = no
        dissipation.
    gravity, forces, torques, distributed, pressure, edge_loads, edge_moments
        Loads, see :class:`ancf_model.loads.Loading`.  Callables of time are
        allowed for ``forces``/``torques``; the saved state holds their values
        at its time, and :meth:`set_state` keeps the callables.
    t0 : float
        Initial time [s] (default 0).
    q0, v0 : ndarray, shape (n_dof,), optional
        Initial coordinates (default: reference) and velocities (default 0);
        projected on the supports, the prescribed ones (see
        :mod:`ancf_model.constraints`) set to their values at ``t0``.
    newton_tol : float
        Newton converges when the estimated error of ``q`` is below
        ``newton_tol * L`` (L the model's length [m]; default 1e-10 [1]).
    max_iter : int
        Newton iterations per attempt (default 20).
    max_halvings : int
        Times a failing step is halved before failure is reported (default 10).
    jit : bool or None
        Run the steps on the compiled loop (:mod:`ancf_model.jit`, needs numba) when it
        covers the model and loads: None follows the process default (on unless
        ``ANCF_MODEL_JIT=0``), False is the numpy path.  Same iterations and results to
        round-off either way.

    Attributes
    ----------
    state : State
        Current ``t, q, v, a``.
    status : {"running", "failed"}
    message : str or None
        Why the last call failed.
    n_steps, n_newton, n_factorizations, n_rejected : int
        Accepted steps, Newton iterations, factorizations, rejected attempts.
    path : {"numba", "numpy"}
        The path the steps run on.
    jit_reason : str
        Why not the compiled path ("" when it runs).
    """

    def __init__(self, model, h_max=1e-4, rho_inf=1.0, gravity=None, forces=None,
                 torques=None, distributed=None, t0=0.0, q0=None, v0=None,
                 newton_tol=1e-10, max_iter=20, max_halvings=10, pressure=None,
                 edge_loads=None, edge_moments=None, jit=None):
        self._configure(model, (h_max, rho_inf, newton_tol, max_iter, max_halvings), t0,
                        (gravity, forces, torques, distributed, pressure, edge_loads,
                         edge_moments), jit)
        q = finite_array("q0", model.q0 if q0 is None else q0, model.n_dof)
        q = model.expand(model.project(q))
        v = model.lift(model.project(finite_array(
            "v0", np.zeros(model.n_dof) if v0 is None else v0, model.n_dof), fixed=False))
        drive = constraints.motion(model, float(t0)) if model.prescribed else None
        if drive is not None:
            q[model.prescribed_dofs], v[model.prescribed_dofs] = drive[0], drive[1]
        self._factor, self._factor_q, self._factor_h = None, None, 0.0
        self._loads_now = (float(t0), self.loading.nodal_at(float(t0)))
        self.state = State(float(t0), q, v, self._initial_acceleration(q, v, drive))
        self.work = 0.0
        self.status, self.message = "running", None
        self.n_steps = self.n_newton = self.n_factorizations = self.n_rejected = 0

    def _configure(self, model, settings, t0, loads, jit=None) -> None:
        """Check and set what a state does not hold: the model, ``settings`` (``h_max,
        rho_inf, newton_tol, max_iter, max_halvings``), the ``loads`` (``gravity,
        forces, torques, distributed``) and the path (``jit``); ``t0`` is checked, in the
        order of the constructor's arguments."""
        h_max, rho_inf, newton_tol, max_iter, max_halvings = settings
        self.model = model
        self.h_max = positive("h_max", h_max, "s")
        if not isinstance(rho_inf, (int, float, np.floating)) or not 0.0 <= rho_inf <= 1.0:
            raise ValueError(f"rho_inf must be a number in [0, 1], got {rho_inf!r}")
        self.rho_inf = float(rho_inf)
        self.newton_tol = positive("newton_tol", newton_tol, "1")
        self.max_iter = count("max_iter", max_iter, 2)
        self.max_halvings = count("max_halvings", max_halvings, 0)
        if not math.isfinite(float(t0)):
            raise ValueError(f"t0 must be finite [s], got {t0!r}")
        self.loading = Loading(model, *loads)
        self._mass_band = system.reduced(model, system.mass_blocks(model))
        self._damped = system.damped(model)  # the model is frozen: asked once, not per step
        self._jit, self.path, self.jit_reason = jit_mod.select(self, jit)

    def _initial_acceleration(self, q, v, drive):
        """Accelerations that balance the loads at rest of the free coordinates
        (``drive``: the prescribed ``q, v, a`` or None)."""
        acc = np.zeros_like(q)
        if drive is not None:
            acc[self.model.prescribed_dofs] = drive[2]
        r = self._balance(q, v, acc, self._loads_now[1])
        free = self.model.T @ linear.factorize(self.model, self._mass_band).solve(
            -self.model.reduce(r))
        return free if drive is None else acc + free

    def _balance(self, q, v, acc, values):
        """Full residual ``M acc + Q_int(q, v) - Q_ext(q)`` under the nodal loads ``values``."""
        mdl, ld = self.model, self.loading
        return (mdl.mass_matrix @ acc + system.internal_force(mdl, q, v)
                - ld.gravity_force - ld.applied(q, values))

    @property
    def t(self) -> float:
        """Current time [s]."""
        return self.state.t

    def set_forces(self, forces) -> None:
        """Hold nodal forces (dict or (n_nodes, dim) array; None: none) [N] constant from
        now on."""
        self.loading.set_forces(forces)
        self._hold_now()

    def set_loads(self, *, forces=None, pressure=None, edge_loads=None) -> None:
        """Hold loads constant from now on; ``None`` keeps the one held.

        Parameters
        ----------
        forces : dict or ndarray (n_nodes, dim), optional
            Nodal forces [N].
        pressure : float, optional
            Plates: the follower pressure [Pa].
        edge_loads : dict, optional
            Plates: ``{edge: (fx, fy, fz)}`` [N/m]; edges not named carry none.

        All are checked before any changes (ValueError).  They are saved in the state.
        """
        ld = self.loading
        if forces is not None:
            forces = ld._nodal_forces(forces)  # checked before anything changes
        ld.set_surface(pressure, edge_loads)
        if forces is not None:
            ld.set_forces(forces)
        self._hold_now()

    def _hold_now(self) -> None:
        """The loads now are the held ones (torques of a time function stay)."""
        ld = self.loading
        self._loads_now = (self.state.t, self._loads_now[1]._replace(
            forces=ld.forces, pressure=ld.pressure, edge_loads=ld.edge_loads))

    def _loads_at(self, t):
        """The nodal loads (:class:`~ancf_model.loads.NodalLoads`) at ``t`` [s]."""
        if self._loads_now[0] == t and not self.loading.time_dependent:
            return self._loads_now[1]
        return self.loading.nodal_at(t)

    def _compiled(self, targets, keep=None):
        """Steps to ``targets`` on the compiled loop: the number accepted, or None (and the
        numpy path from now on) if the loop failed to build."""
        try:
            return self._jit.run(targets, keep)
        except jit_mod.CompileFailed as err:
            self._jit, self.path, self.jit_reason = None, "numpy", str(err)
            return None

    def _advance(self, t_end, depth, h_min) -> bool:
        if self._attempt(t_end):
            return True
        return self._halve(t_end, depth, h_min)

    def _halve(self, t_end, depth, h_min) -> bool:
        """After a failed attempt to ``t_end``: the restart, else the two halves, or False.

        The restart solves the same step again from ``q_{n+1} = q_n`` (no increment)
        instead of the predictor, by Newton's method, given up as soon as a correction
        is not smaller than the one before (outside the region where Newton
        contracts it may find a spurious root of the step's equations); the counters
        count it as part of the rejected attempt.
        """
        self.n_rejected += 1
        if self._attempt(t_end, restart=True):
            return True
        if depth >= self.max_halvings or 0.5 * (t_end - self.state.t) < h_min:
            return False
        t_mid = 0.5 * (self.state.t + t_end)
        return (self._advance(t_mid, depth + 1, h_min)
                and self._advance(t_end, depth + 1, h_min))

    def _snapshot(self):
        return (self.state, self.work, self._factor, self._factor_q, self._factor_h,
                self._loads_now)

    def _restore(self, snap):
        (self.state, self.work, self._factor, self._factor_q, self._factor_h,
         self._loads_now) = snap

    def step_to(self, t, max_steps=None) -> bool:
        """Integrate to exactly ``t`` [s] in equal internal steps of at most ``h_max``.

        The grid is :func:`.timegrid.plan`'s: a span within round-off of a whole number
        of ``h_max`` is that many steps.  ``max_steps`` (int or None: no limit) refuses,
        without stepping, a request that needs more internal steps.  Returns True on
        success.  On failure (too many or too short internal steps, Newton failing even
        after ``max_halvings`` halvings, an arithmetic error) the state is what it was
        before the call, ``status`` is ``"failed"`` and ``message`` says why.
        """
        t0, t = self.state.t, timegrid.target(t, self.state.t)
        if max_steps is not None:
            max_steps = count("max_steps", max_steps, 1)
        if t == t0:
            return True
        n, h_min, problem = timegrid.plan(t0, t, self.h_max, max_steps)
        if problem is not None:
            return self._failed(problem)
        snap = self._snapshot()
        grid = [t if i == n else t0 + (t - t0) * i / n for i in range(1, n + 1)]
        with np.errstate(all="ignore"):  # failures are detected, not warned about
            try:
                if not self._run_grid(grid, h_min):
                    return self._failed(self.message, snap)
            except ArithmeticError as err:  # ZeroDivisionError when h * h underflows, ...
                return self._failed(f"arithmetic failure in the step from t = "
                                    f"{self.state.t!r} s ({type(err).__name__}: {err})", snap)
        self.status, self.message = "running", None
        return True

    def _run_grid(self, grid, h_min) -> bool:
        """Steps to each time of ``grid`` in turn, halving failed ones; False on failure."""
        i = 0
        while i < len(grid):
            done = self._compiled(grid[i:]) if self._jit is not None else None
            if done is None:  # the numpy path
                if not self._advance(grid[i], 0, h_min):
                    return False
                i += 1
                continue
            i += done
            if i < len(grid):
                if not self._halve(grid[i], 0, h_min):
                    return False
                i += 1
        return True

    def step_to_each(self, times, keep=None) -> tuple:
        """:meth:`step_to` each of ``times`` (increasing [s]) in turn, stopping at a failure.

        Returns ``(n, records)``: how many times were reached (the state, ``status`` and
        ``message`` are those of the last :meth:`step_to`) and, for each reached time
        ``times[k]`` with ``keep[k]`` (bool array, optional), ``(t, q, v, work)`` after
        it.  On the compiled path a run of single internal steps, records included, is
        one compiled call (what :func:`ancf_model.simulate` uses).
        """
        k, records = 0, []
        while k < len(times):
            run = self._single_steps(times[k:]) if self._jit is not None else 0
            if not run:
                if not self.step_to(times[k]):
                    return k, records
                k = self._kept(k, keep, records)
                continue
            with np.errstate(all="ignore"):  # as in step_to
                try:
                    done = self._compiled(times[k:k + run],
                                          None if keep is None else keep[k:k + run])
                except ArithmeticError as err:  # as step_to reports it
                    records += self._jit.records
                    self._failed(f"arithmetic failure in the step from t = "
                                 f"{self.state.t!r} s ({type(err).__name__}: {err})",
                                 self._jit.snapshot_before_failure())
                    return k + self._jit.done, records
                if done is None:  # failed to build: the numpy path from now on
                    continue
                records += self._jit.records
                k += done
                if done < run:  # the attempt to times[k] failed: halve, as step_to would
                    snap = self._jit.snapshot_before_failure()
                    h_min = timegrid.shortest_step(self.h_max, self.state.t, times[k])
                    if not self._halve(times[k], 0, h_min):
                        self._failed(self.message, snap)
                        return k, records
                    k = self._kept(k, keep, records)
            self.status, self.message = "running", None
        return k, records

    def _kept(self, k, keep, records) -> int:
        """Append ``(t, q, v, work)`` to ``records`` if ``keep[k]``; returns ``k + 1``."""
        if keep is not None and keep[k]:
            s = self.state
            records.append((s.t, s.q.copy(), s.v.copy(), self.work))
        return k + 1

    def _single_steps(self, times) -> int:
        """How many of ``times`` (from the start) are one valid internal step each."""
        t = np.asarray(times, dtype=float)
        prev = np.concatenate(([self.state.t], t[:-1]))
        span = t - prev
        h_min = timegrid.MIN_STEP_RATIO * np.maximum(self.h_max, np.maximum(abs(prev), abs(t)))
        ok = np.isfinite(t) & (span > 0.0) & (span <= self.h_max) & (span >= h_min)
        return int(np.argmin(ok)) if not ok.all() else t.size

    def _failed(self, message, snap=None) -> bool:
        """Report a failed ``step_to`` (state restored from ``snap`` if given)."""
        if snap is not None:
            self._restore(snap)
        self.status, self.message = "failed", message
        logger.warning("step_to failed: %s", message)
        return False

    def step(self) -> None:
        """Advance by one step of ``h_max`` (with halving); sets ``status``."""
        self.step_to(self.state.t + self.h_max)
