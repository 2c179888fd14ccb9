"""What a stepper exposes of its state: positions, energies, reactions, checkpoints.

A mixin of :class:`ancf_model.GeneralizedAlpha`; it needs ``model``,
``state``, ``loading``, ``work``, ``_balance``, ``_loads_at`` and, for
the state as data, ``_configure``, ``_iteration_factor`` and the private
attributes of the iteration-matrix factorization and the held loads.
"""
import numpy as np

from ..loads import NodalLoads, same_loads
from ..postprocess import energies, reaction_moments, reactions
from ..state import State
from . import checkpoint


class StateAccess:
    """Read-out and checkpoint methods of a stepper (see the module docstring)."""

    def positions(self) -> np.ndarray:
        """Nodal positions (n_nodes, dim) [m]."""
        return self.model.nodal(self.state.q)[0].copy()

    def velocities(self) -> np.ndarray:
        """Nodal velocities (n_nodes, dim) [m/s]."""
        return self.model.nodal(self.state.v)[0].copy()

    def energies(self) -> dict:
        """Kinetic, strain and gravity potential energy [J]; ``work`` of loads.

        ``work`` is that of the applied forces and torques and of the
        prescribed supports (``R_m . dq_p`` per step, ``R_m`` the drive's
        force at the averaged state), so ``T + U + V_g - work`` is
        conserved (to the integrator's order) also while supports move.
        """
        s = self.state
        out = energies(self.model, self.loading, s.q, s.v)
        out["work"] = self.work
        return out

    def reaction(self, moments: bool = False):
        """Support forces on the beam (n_nodes, dim) [N], zero at free nodes.

        The force each pinned, clamped or prescribed support exerts on its
        node: ``R = M a + Q_int - Q_ext`` on the node's held position
        coordinates (only the held components of an
        :class:`~ancf_model.Fixed` support).  At a prescribed (driven) node
        this is the drive force, the inertia of the node's own share of
        mass included.  With ``moments=True`` returns ``(forces,
        moments)``: also the moments [N m] on the beam of the clamps, driven
        clamps and held slope components, (n_nodes,) about +z in 2D or
        (n_nodes, 3) in 3D, zero at other nodes (see
        :func:`ancf_model.postprocess.reaction_moments`).
        """
        s = self.state
        r = self._balance(s.q, s.v, s.a, self._loads_at(s.t))
        forces = reactions(self.model, r)
        return (forces, reaction_moments(self.model, s.q, r)) if moments else forces

    def get_state(self) -> dict:
        """Complete state as plain data (see :mod:`ancf_model.solvers.checkpoint`)."""
        return checkpoint.get_state(self)

    def set_state(self, data: dict) -> None:
        """Restore a state from :meth:`get_state`; ValueError if malformed.

        Nothing is changed when the data are refused.  The saved loads become
        the constant loads; time functions ``forces(t)``, ``torques(t)`` of
        this integrator stay in force (see :mod:`.checkpoint`), and so do
        prescribed motions (:mod:`ancf_model.constraints`): the saved
        ``q, v, a`` hold their values at the saved time.
        """
        checkpoint.restore(self, data)

    def export_state(self) -> dict:
        """The complete internal state as plain data: private copies, no format.

        Keys, in this order: ``t`` [s]; ``q``, ``v``, ``a`` (n_dof,); ``work`` [J]; the
        loads held at ``t`` (the fields of :class:`~ancf_model.loads.NodalLoads`:
        ``forces`` (n_nodes, dim) [N], ``torques`` [N m], ``pressure`` [Pa],
        ``edge_loads`` (n_edges, dim) [N/m]); ``factor_q`` (n_dof,), the
        point of the held factorization of the iteration matrix, or None while none is
        held (also when the next step is due to refactor), and ``factor_h`` [s] (0 with
        None); ``h_max`` [s], ``rho_inf``; the counters ``n_steps``, ``n_newton``,
        ``n_factorizations``, ``n_rejected``.  :meth:`import_state` takes it back;
        :meth:`get_state` adds the format and flattens it.
        """
        s, (_, values) = self.state, self._loads_now
        held = self._factor is not None and self._factor_q is not None \
            and same_loads(self._factor.loads, self.loading.held_dependent())
        out = {"t": s.t, "q": s.q.copy(), "v": s.v.copy(), "a": s.a.copy(), "work": self.work}
        out.update((k, np.array(x, dtype=float)) for k, x in values._asdict().items())
        out.update(factor_q=self._factor_q.copy() if held else None,
                   factor_h=self._factor_h if held else 0.0, h_max=self.h_max,
                   rho_inf=self.rho_inf)
        out.update((k, getattr(self, k)) for k in checkpoint.COUNTERS)
        return out

    def import_state(self, data: dict) -> None:
        """Take the internal state from ``data`` as :meth:`export_state` gives it (the
        values not checked again: :func:`.checkpoint.parse_state` does that).

        The factorization is recomputed at ``factor_q, factor_h``, so the stepper
        continues bit-identically.  ValueError, and nothing changed, when that matrix
        cannot be factored.  The loads become the constant loads; time functions stay.
        """
        factor = None
        values = NodalLoads(*(np.array(data[k], dtype=float) for k in NodalLoads._fields))
        if data["factor_q"] is not None:
            try:
                make = self._iteration_factor if self._jit is None else \
                    self._jit.iteration_factor  # the path's own factorization
                factor = make(data["factor_q"], data["factor_h"], data["rho_inf"],
                              self.loading.held_dependent(values))
            except (np.linalg.LinAlgError, ArithmeticError, FloatingPointError) as err:
                raise ValueError(f"state fields factor_q, factor_h give no usable iteration "
                                 f"matrix ({type(err).__name__}: {err})") from None
        self._factor, self._factor_h = factor, data["factor_h"]
        self._factor_q = None if factor is None else np.array(data["factor_q"], dtype=float)
        self.h_max, self.rho_inf, self.work = data["h_max"], data["rho_inf"], data["work"]
        self.loading.hold(values)
        self.state = State(data["t"], *(np.array(data[k], dtype=float) for k in "qva"))
        self._loads_now = (data["t"], values)
        for k in checkpoint.COUNTERS:
            setattr(self, k, data[k])
        self.status, self.message = "running", None

    @classmethod
    def from_state(cls, model, data: dict, **options):
        """A stepper of ``model`` continuing from :meth:`get_state` data.

        Unlike the constructor followed by :meth:`set_state` it solves no initial
        accelerations: ``t, q, v, a``, ``h_max``, ``rho_inf``, the held loads and the
        counters are the state's.  The keyword arguments are the constructor's
        (``gravity``, ``forces``, ``torques``, ``distributed``, ``newton_tol``,
        ``max_iter``, ``max_halvings``, ``pressure``, ``edge_loads``, ``edge_moments``,
        ``jit``); time functions ``forces(t)``, ``torques(t)`` define the loads after the
        state's time (as with :meth:`set_state`).  ValueError if the data are malformed.
        """
        return cls.from_parsed(model, checkpoint.parse_state(model, data), **options)

    @classmethod
    def from_parsed(cls, model, parsed: dict, *, gravity=None, forces=None, torques=None,
                    distributed=None, newton_tol=1e-10, max_iter=20, max_halvings=10,
                    pressure=None, edge_loads=None, edge_moments=None, jit=None):
        """:meth:`from_state` of data :func:`.checkpoint.parse_state` already checked
        for ``model`` (its result, not checked again: a caller that checked the data
        once need not pay for a second check)."""
        self = cls.__new__(cls)
        self._configure(model, (parsed["h_max"], parsed["rho_inf"], newton_tol, max_iter,
                                max_halvings), parsed["t"],
                        (gravity, forces, torques, distributed, pressure, edge_loads,
                         edge_moments), jit)
        self.import_state(parsed)
        return self
