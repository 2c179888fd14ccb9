"""One step of the generalized-alpha method: iteration matrix, predictor, Newton, update.

The formulation (balance at the intermediate time, the coefficients, the modified
Newton iteration and its restart) is described in :mod:`ancf_model.solvers.dynamics`.
:class:`AlphaStep` is a mixin of :class:`ancf_model.GeneralizedAlpha`, like
:class:`~ancf_model.solvers.readout.StateAccess`; it needs ``model``, ``state``,
``loading``, ``rho_inf``, ``newton_tol``, ``max_iter``, ``message``, ``work``, the
counters, ``_mass_band``, ``_damped``, ``_jit``, ``_compiled``, ``_loads_at``, the
attributes of the held factorization (``_factor``, ``_factor_q``, ``_factor_h``) and
``_loads_now``.
"""
import math

import numpy as np

from .. import constraints, system
from ..loads import same_loads
from ..state import State
from . import linear

#: measured contraction rate above which the next step refactors
REFACTOR_RATE = 0.02


def coefficients(rho_inf: float) -> tuple[float, float, float, float]:
    """``(alpha_m, alpha_f, gamma, beta)`` for a spectral radius in [0, 1]."""
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    return am, af, gamma, 0.25 * (1.0 - am + af) ** 2


class AlphaStep:
    """One generalized-alpha step of a stepper (see the module docstring)."""

    def _dynamic_residual(self, nodal, v, loads):
        """Residual ``r = M acc + Q_int - Q_ext`` at the averaged state (hot path).

        ``nodal`` holds the averaged ``[q | acc]`` rows, ``loads`` the
        :class:`~ancf_model.loads.StepLoads` of the step; ``v`` (damping) may
        be None when it vanishes.  (The sign convention of
        :mod:`ancf_model.elements.base`; Newton solves ``S dz = -r``.)
        """
        mdl = self.model
        r = system.dynamic_residual(mdl, nodal, v) - loads.external
        if loads.dependent:
            r -= self.loading.dependent_force(nodal[:, :mdl.dim].ravel(), loads.values)
        return r

    def _iteration_factor(self, q, h, rho_inf, held=None):
        """Factorization of :meth:`_iteration_matrix`; it keeps ``held`` as its
        attribute ``loads``."""
        factor = linear.factorize(self.model, self._iteration_matrix(q, h, rho_inf, held))
        factor.loads = held
        return factor

    def _iteration_matrix(self, q, h, rho_inf, held=None):
        """The iteration matrix at ``q`` for the step ``h`` [s] under the ``q``-dependent
        loads ``held`` (:meth:`~ancf_model.loads.Loading.held_dependent`, None: none),
        in the storage of :func:`.linear.factorize`."""
        am, af, gamma, beta = coefficients(rho_inf)
        mdl = self.model
        # d(residual)/dq_{n+1} = (1 - af) S: factored so that dz = (...)^-1 (-r)
        ab = (1.0 - am) / (beta * h * h) * self._mass_band
        ab = ab + (1.0 - af) * system.reduced(mdl, system.stiffness_blocks(mdl, q))
        if self._damped:
            ce = system.damping_blocks(mdl, q)
            ab = ab + (1.0 - af) * gamma / (beta * h) * system.reduced(mdl, ce)
        if held is not None:  # Q_ext(q) in the residual: -(1 - af) K_L
            kl = mdl.Tt @ self.loading.dependent_stiffness(q, held) @ mdl.T
            ab = ab - (1.0 - af) * linear.symmetric_values(mdl, kl)
        return ab

    def _factorize(self, q, h):
        self._factor = self._iteration_factor(q, h, self.rho_inf,
                                              self.loading.held_dependent())
        self._factor_q, self._factor_h = q.copy(), h
        self.n_factorizations += 1

    def _attempt(self, t_new, restart=False) -> bool:
        """One step to ``t_new``; on success the state is replaced.

        Modified Newton (:meth:`_newton`, stopping as :meth:`_verdict` says) on the
        increment ``q_{n+1} - q_n``.  The iteration tracks the alpha-averaged ``q``,
        ``a`` (and ``v`` with damping) directly.  ``work`` adds the loads' and drives'
        work (:meth:`_step_work`).  ``restart``: the restart of
        :meth:`~ancf_model.solvers.dynamics.GeneralizedAlpha._halve` (numpy code on
        either path).
        """
        if self._jit is not None and not restart:
            done = self._compiled([t_new])
            if done is not None:
                return done == 1
        s, mdl = self.state, self.model
        if self._factor is not None and not same_loads(self._factor.loads,
                                                       self.loading.held_dependent()):
            self._factor = None  # its load stiffness is not that of the loads now
        h = t_new - s.t
        am, af, gamma, beta = coefficients(self.rho_inf)
        inputs = self._inputs_at(t_new)
        if inputs is None:
            return False
        values, drive = inputs
        loads = self.loading.step(self._loads_at(s.t), values, af)
        pred = h * s.v + (0.5 * h * h) * s.a       # q_{n+1} - q_n, constant acceleration
        vm0 = s.v + ((1 - af) * h) * s.a if self._damped else None
        qm0, am0 = s.q + (1 - af) * pred, s.a
        if drive is not None:
            am0 = constraints.averages(mdl, s, drive, qm0, vm0, am, af)
        start = mdl.lift(mdl.project(-pred, fixed=False)) if restart else None
        u, nodal = self._newton(h, qm0, vm0, am0, loads, start)
        if u is None:
            return False
        total = pred + u
        if drive is not None:  # the prescribed increment, not Newton's
            p = mdl.prescribed_dofs
            total[p] = drive[0] - s.q[p]
        work = self._step_work(total, u, nodal, vm0, h, loads, drive)
        cq, cv = 1.0 / (beta * h * h), gamma / (beta * h)
        q1, v1, a1 = s.q + total, s.v + h * s.a + cv * u, s.a + cq * u
        if drive is not None:  # exactly the prescribed values, not Newmark's
            for x, value in zip((q1, v1, a1), drive):
                x[mdl.prescribed_dofs] = value
        self._accept(t_new, q1, v1, a1, values, work)
        return True

    def _inputs_at(self, t):
        """Nodal loads and prescribed motion (or None) at ``t``; None with
        ``message`` set when a time function returns a bad value."""
        try:
            values = self._loads_at(t)
        except ValueError as err:  # a load callable returned a bad value
            self.message = f"loads at t = {t:.9g} s are invalid: {err}"
            return None
        try:
            drive = constraints.motion(self.model, t) if self.model.prescribed else None
        except ValueError as err:  # a prescribed-motion function returned a bad value
            self.message = f"prescribed motion at t = {t:.9g} s is invalid: {err}"
            return None
        return values, drive

    def _step_work(self, total, u, nodal, vm0, h, loads, drive) -> float:
        """Work [J] of the loads and drives over the increment ``total`` of ``q``.

        ``u``, ``nodal`` are :meth:`_newton`'s results from the averaged predicted
        velocities ``vm0``, ``h`` [s] the step, ``loads`` its
        :class:`~ancf_model.loads.StepLoads` and ``drive`` the prescribed ``q, v, a`` at
        its end (or None): the applied and the ``q``-dependent loads' work at the
        averaged state, and the drive's ``R_m . dq_p``.
        """
        mdl = self.model
        work = 0.0
        if drive is not None:  # the drive's work R_m . dq_p, R_m at the averaged state
            _, af, gamma, beta = coefficients(self.rho_inf)
            p = mdl.prescribed_dofs
            vm = None if vm0 is None else vm0 + ((1 - af) * gamma / (beta * h)) * u
            work = float(self._dynamic_residual(nodal, vm, loads)[p] @ total[p])
        work += float(loads.applied @ total) if loads.applied is not None else 0.0
        if loads.dependent:
            qm = nodal[:, :mdl.dim].ravel()
            work += float(self.loading.dependent_force(qm, loads.values) @ total)
        return work

    def _newton(self, h, qm0, vm0, am0, loads, start=None):
        """Modified Newton iterations of one step from the predictor.

        ``qm0``, ``vm0`` are the alpha-averaged predicted coordinates and
        (with damping, else None) velocities; ``am0`` the accelerations of
        the predictor, ``a_n`` on the free coordinates (the averaged
        accelerations are ``am0 + (1 - alpha_m) / (beta h^2) u``).  The iterate is
        kept as nodal rows ``[q_m | a_m]`` (see :func:`ancf_model.assembly.fused_force`),
        updated by one broadcast per iteration.  Returns the correction
        ``u`` of ``q_{n+1}`` and the final nodal rows ``[q_m | a_m]``, or
        ``(None, None)`` with ``message`` set.  ``start`` (a restart, see
        :meth:`~ancf_model.solvers.dynamics.GeneralizedAlpha._halve`): the first ``u``;
        Newton's method, refactored at every iterate, so it stops on a correction below
        tolerance, or fails on one not smaller than the last.  When to stop:
        :meth:`_verdict`.
        """
        s, mdl, d = self.state, self.model, self.model.dim
        am, af, gamma, beta = coefficients(self.rho_inf)
        c_vel = (1 - af) * gamma / (beta * h)
        tol, free = self.newton_tol * mdl.length, mdl.free_slice
        base = np.concatenate((qm0.reshape(-1, d), am0.reshape(-1, d)), axis=1)
        scale = np.array([1 - af, (1 - am) / (beta * h * h)])[:, None]

        def averaged(u):  # the iterate's averaged rows [q_m | a_m] and velocities v_m
            return (base + (u.reshape(-1, 1, d) * scale).reshape(-1, 2 * d),
                    None if vm0 is None else vm0 + c_vel * u)

        u = np.zeros_like(qm0) if start is None else start
        nodal, vm = (base, vm0) if start is None else averaged(u)
        fresh, prev, last = False, None, math.inf
        for _ in range(self.max_iter):
            refactor = self._factor is None or abs(h - self._factor_h) > 1e-9 * h \
                or start is not None
            dz = self._correction(nodal, vm, loads, h, refactor)
            if dz is None:
                return None, None
            if refactor:
                fresh, prev = True, None
            if free is not None:
                u[free] += dz
            else:
                u += mdl.lift(dz)
            nodal, vm = averaged(u)
            self.n_newton += 1
            err = abs(dz).max()
            if not math.isfinite(err):
                self.message = f"Newton iterate is not finite at t = {s.t:.9g} s"
                return None, None
            if start is not None and err >= last:
                break  # Newton's method not contracting: the restart is given up
            last, verdict = err, self._verdict(err, prev, tol, fresh)
            if verdict:
                return u, nodal
            if verdict is False:
                break  # diverging with a factor made in this step
            prev = err
        self.message = f"Newton did not converge at t = {s.t:.9g} s with step {h:.3g} s"
        return None, None

    def _correction(self, nodal, vm, loads, h, refactor):
        """The Newton correction ``dz`` (reduced coordinates) at the iterate ``nodal``,
        ``vm`` (see :meth:`_newton`) under the step ``loads``, the iteration matrix first
        refactored there for the step ``h`` [s] if ``refactor``; None with ``message`` set
        when that matrix is singular."""
        mdl, free = self.model, self.model.free_slice
        try:
            if refactor:
                self._factorize(nodal[:, :mdl.dim].ravel(), h)
            r = self._dynamic_residual(nodal, vm, loads)
            # -solve(r) == solve(-r) bit for bit: IEEE rounding is sign-symmetric
            return -self._factor.solve(r[free] if free is not None else mdl.reduce(r))
        except np.linalg.LinAlgError as err:
            self.message = f"iteration matrix is singular at t = {self.state.t:.9g} s ({err})"
            return None

    def _verdict(self, err, prev, tol, fresh):
        """Whether Newton stops after a correction of size ``err`` [m]: True when it has
        converged, False when it diverges, None to go on.

        Converged: the estimated error ``rate / (1 - rate) * |dz|`` is below tolerance,
        the contraction rate being measured in this step (so at least two iterations),
        or a correction is below tolerance by itself.  Accepting one iteration on a
        remembered rate was tried and rejected: the Newton error in ``q`` enters the
        acceleration multiplied by ``1 / (beta h^2)`` and, undamped at ``rho_inf = 1``,
        accumulates over the steps.
        ``prev`` is the correction before it with the same factor (None: none, so no
        contraction rate is measured), ``tol`` [m] the tolerance and ``fresh`` whether the
        factor was made in this step.  Sets ``_factor`` to None when slow contraction
        calls for a refactorization: at the next iterate, or at the next step once
        converged.
        """
        rate = err / prev if prev is not None else None
        if err <= tol or (rate is not None and rate < 1.0 and rate / (1.0 - rate) * err <= tol):
            if rate is not None and rate > REFACTOR_RATE and not fresh:
                self._factor = None  # slow contraction: refactor next step
            return True
        if rate is not None and rate > 0.5:
            if fresh and rate > 1.0:
                return False
            if not fresh:
                self._factor = None  # refactor at the current iterate
        return None

    def _accept(self, t_new, q1, v1, a1, values, work):
        self.work += work
        self.state = State(t_new, q1, v1, a1)
        self._loads_now = (t_new, values)
        self.n_steps += 1
