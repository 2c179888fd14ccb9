"""Static equilibrium: Newton's method with line search and load stepping.

Solves ``T^T (Q_int(q) - lam Q_ext(q)) = 0`` for ``lam`` stepping from 0
to 1.  Increments adapt: a failed increment is halved (up to
``max_cuts`` times), an easy one (few iterations) doubles the next.
Each Newton step uses the analytic tangent ``K - lam dQ_ext/dq``
(the configuration-dependent loads, torques, contribute a load stiffness:
:meth:`ancf_model.loads.Loading.dependent_stiffness`).  Globalisation is by the load
increments: full Newton steps converge fastest for ANCF beams (a residual
or energy line search stalls on the stiff axial terms after the first,
linear-looking step), so a step is only shortened when it leads to a
non-finite residual, and an increment is rejected when the iterations
diverge or do not converge in ``max_iter``.  The Newton systems are solved by
SuperLU with the COLAMD order (:class:`ancf_model.solvers.linear.SparseFactor`):
the tangent is unsymmetric under 3D torques.

Singular starts.  A tangent that is not positive definite at the start of
an increment (a free rotation about a pin at zero stress, a cable with no
out-of-plane stiffness, a column compressed beyond buckling) is
regularised by pseudo-transient continuation (Kelley & Keyes, SIAM J.
Numer. Anal. 35 (1998) 508-523, doi:10.1137/S0036142996304796): the steps
solve ``(K + mu M) dz = -r``, each limited to ``MAX_STEP`` (a quarter of
the beam length, or 0.25 in a slope), with ``mu`` shrinking with the
residual and by ``DECAY`` per iteration, until the tangent is positive
definite; then plain Newton steps follow.  The fixed points are the
equilibria ``r = 0`` themselves, and a descent tends to the stable one (a
pinned pendulum released horizontally hangs).  A model whose tangent is
positive definite at the start (any clamped beam) takes exactly the plain
Newton steps.  The test costs one banded Cholesky factorization per
regularised iteration (see :mod:`ancf_model.solvers.stability`).
A model free to translate rigidly, with nothing resisting the translation and a net
dead load along it, has no equilibrium at all; that is reported before any
iteration (:func:`_unheld_net_force`).
Measured (2026-12-16): the very flexible pendulum hangs in 7 (elastic
line) or 26 (Green) iterations for n = 2 ... 16; a steel bar (E = 207 GPa,
L = 2 m, 0.1 m square) in 6 (elastic line) or about 40 (Green: more than
the default ``max_iter = 30``, so that solve fails as a status).
"""
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from .. import assembly, constraints, postprocess, system
from ..loads import Loading
from ..validation import count, finite_array, positive
from . import linear, stability

#: initial regularisation of a singular start, times |M^-1 r|_max / L [1/s^2]
REGULARISATION = 1.0
#: factor by which the regularisation shrinks per iteration
DECAY = 0.5
#: largest change of a nodal position [L] or slope [1] in one regularised step
MAX_STEP = 0.25


class _Mass(NamedTuple):
    csr: sp.csr_matrix   # reduced mass matrix
    band: np.ndarray     # the same in LAPACK upper band storage (None for a wide band)
    diagonal: np.ndarray


@dataclass
class StaticResult:
    """Result of :func:`solve_static`.

    Attributes
    ----------
    success : bool
        Whether the full load (``load_factor == 1``) was reached.
    message : str
    q : ndarray, shape (n_dof,)
        Equilibrium coordinates (the last converged ones on failure).
    positions, slopes : ndarray, shape (n_nodes, dim)
        Nodal positions [m] and slope vectors [1].
    tip : ndarray, shape (dim,)
        Position of the tip [m] (:meth:`ancf_model.Model.tip_point`: the node set
        ``"tip"``'s node, or a plate's right-edge centre interpolated between nodes).
    iterations : int
        Newton iterations over all increments.
    residual : float
        Max-norm of the reduced residual at ``q`` [N, N m].
    load_factor : float
        Fraction of the load in equilibrium at ``q``.
    increments : int
        Accepted load increments.
    stable : bool
        Whether the equilibrium at ``q`` is stable: no eigenvalue of the
        reduced tangent pencil ``(K, M)`` below ``-tau`` (see
        :mod:`ancf_model.solvers.stability`).  Neutral modes (rigid-body
        motion of an unsupported beam) count as stable.  Judged on the
        symmetric part of the tangent (exact for conservative loads:
        forces, gravity, 2D torques; 3D torques are not conservative).
    reactions : ndarray, shape (n_nodes, dim)
        Forces [N] of the supports on the beam at ``q`` (as
        ``GeneralizedAlpha.reaction()``: ``Q_int - load_factor Q_ext`` on
        the held position coordinates), zero at free nodes and in the free
        directions of a :class:`~ancf_model.Fixed` support.
    reaction_moments : ndarray, shape (n_nodes,) in 2D, (n_nodes, 3) in 3D
        Moments [N m] of the supports on the beam: clamps, driven clamps and
        held slope components (:func:`ancf_model.postprocess.reaction_moments`),
        zero elsewhere.
    """

    success: bool
    message: str
    q: np.ndarray
    positions: np.ndarray
    slopes: np.ndarray
    tip: np.ndarray
    iterations: int
    residual: float
    load_factor: float
    increments: int
    stable: bool
    reactions: np.ndarray
    reaction_moments: np.ndarray


def _external(loading, q):
    """``Q_ext(q)`` [N] of the (constant) loads, gravity included."""
    return loading.gravity_force + loading.applied(q, loading.held)


def _residual(model, loading, q, lam):
    return model.reduce(system.internal_force(model, q) - lam * _external(loading, q))


def _tangent(model, loading, q, lam):
    """``K - lam dQ_ext/dq`` on the free coordinates (CSC)."""
    k = assembly.reduced_csr(model, system.stiffness_blocks(model, q))
    kl = loading.dependent_stiffness(q, loading.held)
    if kl is not None:
        k = k - lam * (model.Tt @ kl @ model.T)
    return k.tocsc()


def _newton(model, loading, q, lam, max_iter, tol, fscale, mass):
    """Newton iterations at load factor ``lam``: (ok, q, iterations, residual, message).

    A start whose tangent is not positive definite (see the module
    docstring) takes regularised steps ``(K + mu M) dz = -r`` until the
    tangent is positive definite, then plain Newton steps.
    """
    r = _residual(model, loading, q, lam)
    res = res0 = np.max(np.abs(r))
    mu0 = mu = tau = 0.0
    for k in range(1, max_iter + 1):
        if not np.isfinite(res):
            return False, q, k, res, "residual is not finite"
        if res <= tol * fscale:
            return True, q, k - 1, res, "converged"
        tangent = _tangent(model, loading, q, lam)
        if k == 1 or mu > 0.0:  # regularised until the tangent is positive definite
            definite, tau = _definite(model, tangent, mass)
            if k == 1 and not definite:
                mu0 = _initial_shift(model, mass, r)
            mu = 0.0 if definite else max(mu0 * min(1.0, res / res0) * DECAY ** (k - 1), tau)
        try:
            dz = linear.SparseFactor(tangent + mu * mass.csr if mu > 0.0 else tangent).solve(-r)
        except np.linalg.LinAlgError as err:
            return False, q, k, res, _singular_message(model, tangent, mass, err)
        if not np.all(np.isfinite(dz)):
            return False, q, k, res, "Newton increment is not finite"
        step = 1.0 if mu == 0.0 else _limit(model, dz)
        for _ in range(8):
            q_new = q + step * (model.T @ dz)
            r_new = _residual(model, loading, q_new, lam)
            res_new = np.max(np.abs(r_new))
            if np.isfinite(res_new):
                break
            step *= 0.5
        if k > 5 and res_new > 1e3 * res0 and mu0 == 0.0:
            return False, q, k, res_new, "Newton iterations diverge"
        q, r, res = q_new, r_new, res_new
        small = step * np.max(np.abs(dz)) <= tol * model.length
        if small and mu <= tau and np.isfinite(res):
            return True, q, k, res, "converged"
    return False, q, max_iter, res, f"no convergence in {max_iter} Newton iterations"


def _limit(model, dz) -> float:
    """Step factor that keeps a regularised step within ``MAX_STEP``."""
    pos, slo = model.nodal(model.lift(dz))
    size = max(np.max(np.abs(pos)) / model.length, np.max(np.abs(slo)))
    return min(1.0, MAX_STEP / size) if size > 0.0 else 1.0


def _definite(model, tangent, mass):
    """Whether the tangent pencil's eigenvalues all exceed ``tau``, and ``tau`` [1/s^2]."""
    tau = stability.threshold(tangent, mass.diagonal)
    return stability.definite(tangent, mass, tau, model.pattern.u), tau


def _initial_shift(model, mass, r) -> float:
    """``mu0`` [1/s^2] of a singular start.

    The acceleration ``a = M^-1 r`` that the out-of-balance force would
    cause (largest over the nodal positions) divided by the beam length,
    times ``REGULARISATION``: the first step turns a pinned pendulum by
    about a radian (and ``MAX_STEP`` limits it further).
    """
    mass_factor = linear.factorize(model, assembly.reduced(model, system.mass_blocks(model)))
    acc = model.nodal(model.lift(mass_factor.solve(r)))[0]
    return REGULARISATION * float(np.max(np.abs(acc))) / model.length


def _singular_message(model, tangent, mass, err):
    tau = stability.threshold(tangent, mass.diagonal)
    n = stability.zero_modes(tangent, mass.csr, tau)
    what = "zero-stiffness modes" if n is None else f"{n} zero-stiffness modes"
    hint = model.element.singular_hint(model.constants)
    return f"the tangent is singular: the model has {what}{hint} ({err})"


def solve_static(model, forces=None, torques=None, gravity=None, distributed=None, *,
                 n_increments: int = 1, max_iter: int = 30, tol: float = 1e-10,
                 max_cuts: int = 30, q_start=None, t: float = 0.0, pressure=None,
                 edge_loads=None, edge_moments=None) -> StaticResult:
    """Static equilibrium under the given loads.

    Parameters
    ----------
    model : Model
    forces : dict or array, optional
        Nodal forces [N]: ``{node: vector}`` (0-based; negative indices count
        from the end, -1 the last node: the tip of a chain) or an array
        (n_nodes, dim).
    torques : dict or array, optional
        Nodal torques [N m]: scalars about +z in 2D, vectors in 3D.
    gravity : sequence of float, optional
        Gravitational acceleration (dim,) [m/s^2].
    distributed : sequence of float, optional
        Load per unit reference length (beams) or area (plates) (dim,) [N/m, N/m^2].
    n_increments : int
        Initial number of equal load increments (>= 1, default 1); adapted on the way.
    max_iter : int
        Newton iterations per increment before the increment is cut (default 30).
    tol : float
        Convergence [1] (default 1e-10): residual <= tol * F (the largest load or
        ``model.force_scale``, whichever is larger [N]), or Newton increment
        <= tol * L (the model's length [m]).
    max_cuts : int
        Increment halvings allowed before giving up (default 30).
    q_start : ndarray, optional
        Starting coordinates (default: the reference configuration).
    t : float
        Time [s] (default 0) at which prescribed supports (:mod:`ancf_model.constraints`)
        are taken: their nodes sit at ``position(t)``.  The start moves them
        there from ``q_start``; the load stepping does not ramp that
        displacement, so a large one may need a better ``q_start``.
    pressure : float, optional
        Plates: follower pressure [Pa] on the current normal (positive along
        ``+n``), ramped with the load factor; its load stiffness is in the tangent.
    edge_loads : dict, optional
        Plates: ``{edge: (fx, fy, fz)}`` dead loads per unit reference edge
        length [N/m] (see :class:`ancf_model.loads.Loading`).
    edge_moments : dict, optional
        Plates: ``{edge: m}`` moments per unit reference edge length [N] about the
        edge's reference tangent (ramped with the load factor).

    Returns
    -------
    StaticResult
        ``success=False`` with a message when the load cannot be carried;
        numerical failure never raises.
    """
    n_increments = count("n_increments", n_increments, 1)
    max_iter = count("max_iter", max_iter, 1)
    max_cuts = count("max_cuts", max_cuts, 0)
    tol = positive("tol", tol, "1")
    if callable(forces) or callable(torques):
        raise ValueError("forces and torques must be constant for solve_static, got a callable")
    loading = Loading(model, gravity, forces, torques, distributed, pressure, edge_loads,
                      edge_moments)
    q_p = constraints.fixed_part(model, constraints.is_time(t))
    q = model.q0.copy() if q_start is None else _start(model, q_start, q_p)
    q[model.prescribed_dofs] = q_p[model.prescribed_dofs]
    ext = model.reduce(_external(loading, q))
    fscale = max(np.max(np.abs(ext)), model.force_scale)
    m_csr = assembly.reduced_csr(model, system.mass_blocks(model)).tocsc()
    narrow = model.pattern.u <= linear.MAX_BANDED_SUPERDIAGONALS
    mass = _Mass(m_csr, assembly.banded(model, system.mass_blocks(model)) if narrow else None,
                 m_csr.diagonal())
    lam, dlam, total, cuts, accepted = 0.0, 1.0 / n_increments, 0, 0, 0
    blocked = _unheld_net_force(model, loading, q, ext, fscale)
    message = blocked or "converged"
    while lam < 1.0 and not blocked:
        trial = min(1.0, lam + dlam)
        ok, q_new, it, res, message = _newton(model, loading, q, trial, max_iter, tol, fscale,
                                              mass)
        total += it
        if ok:
            q, lam, accepted = q_new, trial, accepted + 1
            if it <= 6:
                dlam *= 2.0
            continue
        cuts += 1
        dlam *= 0.5
        if cuts > max_cuts:
            message = (f"load factor {lam:.6g} reached; increment cut {max_cuts} times, "
                       f"last failure: {message}")
            break
    res = float(np.max(np.abs(_residual(model, loading, q, lam))))
    pos, slo = model.nodal(q)
    return StaticResult(lam >= 1.0, message, q, pos.copy(), slo.copy(),
                        model.tip_point(q), total, res, lam, accepted,
                        _stable(model, loading, q, lam, mass),
                        *_reactions(model, loading, q, lam))


def _unheld_net_force(model, loading, q, ext, fscale) -> str:
    """Why no equilibrium can exist, when the supports leave a rigid translation free,
    nothing resists it and the dead loads push along it ("" otherwise).

    Along a free translation ``u`` (every node's position moved by the same unit
    vector, the other nodal vectors unchanged, admissible for ``q = q_fixed + T z``)
    the internal force does no work, ``u^T Q_int(q) = 0`` for every ``q``, when the
    tangent annihilates ``u`` (no spring to ground); the residual's component along
    ``u`` is then ``-lam u^T Q_ext``, which the dead loads (forces, gravity,
    distributed and edge loads; torques and edge moments are couples) keep away from
    zero.  Newton's method would spend ``max_cuts`` halvings to find that out (minutes
    for a plate).  A follower pressure turns with the body, so it is not judged here.
    ``ext`` is ``T^T Q_ext(q)`` [N], the reduced external force :func:`solve_static`
    has made.
    """
    nodal = np.zeros((model.n_nodes, model.element.vectors_per_node + 1, model.dim))
    if loading.pressure or nodal.size != model.n_dof:
        return ""
    k = None
    for axis in range(model.dim):
        nodal[...] = 0.0
        nodal[:, 0, axis] = 1.0
        u = nodal.ravel()
        z = model.project(u, fixed=False)
        if not np.allclose(model.lift(z), u, rtol=0.0, atol=1e-12):
            continue  # a support holds this translation
        net = float(z @ ext)  # u^T Q_ext = z^T T^T Q_ext, as u = T z
        if abs(net) <= 1e-9 * fscale:
            continue
        k = _tangent(model, loading, q, 0.0) if k is None else k  # assembled once
        if np.max(np.abs(k @ z)) > 1e-9 * abs(k).max() * np.max(np.abs(z)):
            continue  # something resists it (a spring to ground)
        name = "xyz"[axis]
        return (f"no static equilibrium: no support holds the model against translation "
                f"along {name}, and the loads have a net force of {net:.6g} N along {name} "
                f"(add a support, or balance the loads)")
    return ""


def _stable(model, loading, q, lam, mass) -> bool:
    """No eigenvalue of the tangent pencil below ``-tau`` (one Cholesky or L D L^T)."""
    tangent = _tangent(model, loading, q, lam)
    return stability.definite(tangent, mass, -stability.threshold(tangent, mass.diagonal),
                              model.pattern.u)


def _reactions(model, loading, q, lam) -> tuple:
    """Support forces [N] and moments [N m] on the beam at ``q`` and load factor ``lam``."""
    r = system.internal_force(model, q) - lam * _external(loading, q)
    return postprocess.reactions(model, r), postprocess.reaction_moments(model, q, r)


def _start(model, q_start, q_p):
    """``q_p + T T^T (q_start - q_fixed)``: ``q_start`` on the supports at ``t``."""
    q = finite_array("q_start", q_start, model.n_dof)
    return q_p + model.lift(model.project(q))
