"""The element kernels of the compiled loop, chosen when numba types the loop.

A beam model's constants are (8, n_elements, n) (:mod:`.beams`), a plate
model's (n_elements, n, N_ROWS, 3) (:mod:`.plates`): :func:`force` and
:func:`damping_force` pick the kernels by that shape while numba compiles
their caller, so the loop compiled for beams holds no plate code and the
plates' loop is compiled (or loaded from the cache) only when a plate model
first runs.
"""
from numba.extending import overload

from . import beams, parts, plates
from .options import JIT


def force(dim, strain, curved, n, dyn, G, index, dof_index, con, nodal, out, scratch):
    """``out += M acc + dU/dq`` of every element (compiled only: see the module)."""
    raise NotImplementedError("compiled code only")


def damping_force(dim, strain, n, G, index, dof_index, con, nodal, vrows, out):
    """``out += C(q) v`` of every element (compiled only: see the module)."""
    raise NotImplementedError("compiled code only")


def dependent_force(dim, torque, sw, pressure, G, index, dof_index, con, nodal, out, sign):
    """``out += sign Q``: the q-dependent loads' force, the nodal torques' (beams) or the
    follower pressure's (plates) (compiled only: see the module)."""
    raise NotImplementedError("compiled code only")


@overload(dependent_force, jit_options=JIT)
def _dependent_force(dim, torque, sw, pressure, G, index, dof_index, con, nodal, out, sign):
    if con.ndim == 3:
        def beam(dim, torque, sw, pressure, G, index, dof_index, con, nodal, out, sign):
            parts.torques(dim, torque, nodal, out, sign)
        return beam

    def plate(dim, torque, sw, pressure, G, index, dof_index, con, nodal, out, sign):
        plates.pressure_force(G, index, dof_index, sw, pressure, nodal, out, sign)
    return plate


@overload(force, jit_options=JIT)
def _force(dim, strain, curved, n, dyn, G, index, dof_index, con, nodal, out, scratch):
    if con.ndim == 3:
        def beam(dim, strain, curved, n, dyn, G, index, dof_index, con, nodal, out, scratch):
            beams.fused_force(dim, strain, curved, n, dyn, G, index, dof_index, con, nodal,
                              out, scratch)
        return beam

    def plate(dim, strain, curved, n, dyn, G, index, dof_index, con, nodal, out, scratch):
        plates.force(G, index, dof_index, con, dyn, nodal, out)
    return plate


@overload(damping_force, jit_options=JIT)
def _damping_force(dim, strain, n, G, index, dof_index, con, nodal, vrows, out):
    if con.ndim == 3:
        def beam(dim, strain, n, G, index, dof_index, con, nodal, vrows, out):
            beams.damping_force(dim, strain, n, G, index, dof_index, con, nodal, vrows, out)
        return beam

    def plate(dim, strain, n, G, index, dof_index, con, nodal, vrows, out):
        plates.damping_force(G, index, dof_index, con, nodal, vrows, out)
    return plate
