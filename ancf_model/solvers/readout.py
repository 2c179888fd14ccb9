"""What a stepper exposes of its state: positions, energies, reactions, checkpoints.

A mixin of :class:`ancf_model.GeneralizedAlpha`; it needs ``model``,
``state``, ``loading``, ``work``, ``_balance`` and ``_loads_at``.
"""
import numpy as np

from ..postprocess import energies, reaction_moments, reactions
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
        r = self._balance(s.q, s.v, s.a, *self._loads_at(s.t))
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
