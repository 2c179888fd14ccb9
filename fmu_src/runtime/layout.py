"""Index layout shared by the FMI variable table and the runtime.

The runtime computes every output into one flat vector ``y`` and keeps the inputs in one
flat vector ``u``; the FMI variables index into them.  Node indices here are 0-based,
the model's own numbering (its root and tip are ``Model.root_node`` and ``tip_node``);
the FMI names are 1-based (``node[k]`` is node ``k - 1``).

``u`` (``n_nodes * dim``): nodal forces, ``u[i * dim + c]`` = force on node ``i`` along
axis ``c`` [N].

``y`` (``n_nodes * dim + 2 * dim + 3``):

* ``y[i * dim + c]`` - position of node ``i``, axis ``c`` [m]
* ``y[tip_velocity(...) + c]`` - tip velocity [m/s]
* ``y[root_force(...) + c]`` - support reaction on the root node [N]
* ``y[energy(...) + k]`` - kinetic, strain, gravity potential energy [J]
"""

AXES = ("x", "y", "z")
ENERGIES = ("kinetic", "strain", "potential")


def position(dim: int, node: int, axis: int) -> int:
    """Index of a nodal position coordinate in ``y`` (``node`` 0-based)."""
    return node * dim + axis


def tip_velocity(dim: int, n_nodes: int) -> int:
    """Offset of the tip velocity block in ``y``."""
    return n_nodes * dim


def root_force(dim: int, n_nodes: int) -> int:
    """Offset of the root reaction block in ``y``."""
    return n_nodes * dim + dim


def energy(dim: int, n_nodes: int) -> int:
    """Offset of the energy block (kinetic, strain, potential) in ``y``."""
    return n_nodes * dim + 2 * dim


def output_size(dim: int, n_nodes: int) -> int:
    """Length of the output vector ``y``."""
    return energy(dim, n_nodes) + len(ENERGIES)


def force(dim: int, node: int, axis: int) -> int:
    """Index of a nodal force component in ``u`` (``node`` 0-based)."""
    return node * dim + axis


#: ``support`` parameter codes -> ``root`` argument of ``ancf_model.straight_beam``
SUPPORTS = {0: "free", 1: "pinned", 2: "clamped"}
