"""Building a :class:`~ancf_model.Model`: tables, reference, constraints, pattern.

Everything independent of the state is computed once here, from a mesh,
an element object, per-element material arrays, supports, discrete parts
(:mod:`ancf_model.attachments`) and ties between nodes (joined bodies,
:func:`ancf_model.join`): the element object's quadrature tables and
reference strains, the constant mass blocks and the gravity / line-load
maps, the constraint map ``q = q_fixed(t) + T z`` and the reduced
assembly pattern of elements and parts.
"""
import numpy as np

from . import assembly, constraints, dofs
from .solvers import linear

#: material parameters of a beam element, per element, and their units
MATERIAL = {"youngs_modulus": "Pa", "density": "kg/m^3", "area": "m^2",
            "second_moment": "m^4", "damping": "s"}


def tie(target, coef, q_fixed, ties, dim: int):
    """Make tied nodes share coordinates: ``(node_b, node_a, kind, scale)`` each.

    ``"hinge"`` ties node b's position to node a's, ``"rigid"`` also its
    slope (``r'_b = scale r'_a``).  Chains of ties resolve in any order;
    the reduced numbering is then compressed (its order kept).
    """
    if not ties:
        return target, coef, q_fixed
    target, coef, q_fixed = target.copy(), coef.copy(), q_fixed.copy()
    for _ in range(len(ties) + 1):
        old = target.copy()
        for b, a, kind, scale in ties:
            pairs = [(dofs.position_dofs(b, dim), dofs.position_dofs(a, dim), 1.0)]
            if kind == "rigid":
                pairs.append((dofs.slope_dofs(b, dim), dofs.slope_dofs(a, dim), scale))
            for rb, ra, s in pairs:
                target[rb], coef[rb], q_fixed[rb] = target[ra], s * coef[ra], s * q_fixed[ra]
        if np.array_equal(old, target):
            break
    used = np.unique(target[target >= 0])
    renumber = np.full(int(target.max()) + 2, -1)
    renumber[used] = np.arange(used.size)
    return np.where(target >= 0, renumber[target], -1), coef, q_fixed


def _layout(mesh, q0, dim, supports, element_index, parts, ties) -> dict:
    """The constraint map, element DOFs, assembly pattern and linear-solver choice.

    The free coordinates are numbered node by node in a fill-reducing order
    (:func:`ancf_model.assembly.fill_order`, springs and ties counting as
    couplings); the chain ``0-1-2-...`` keeps the node order.
    """
    chain = mesh.is_chain and not ties
    pairs = np.concatenate((np.stack((parts.nodes, parts.others), axis=1)[parts.others >= 0],
                            np.array([t[:2] for t in ties], dtype=int).reshape(-1, 2)))
    order = None if chain else assembly.fill_order(mesh.connectivity, mesh.n_nodes, pairs)
    target, coef, q_fixed = dofs.reduction(q0, dim, constraints.kinds(supports, dim), order,
                                           n_vectors=mesh.vectors.shape[1] + 1)
    target, coef, q_fixed = tie(target, coef, q_fixed, ties, dim)
    prescribed, prescribed_dofs = constraints.prescribed_dofs(supports, dim)
    T = dofs.reduction_matrix(target, coef)
    rows = np.flatnonzero(target >= 0)
    selection = bool(np.all(coef[rows] == 1.0) and np.all(np.diff(target[rows]) == 1))
    contiguous = selection and rows.size and rows[-1] - rows[0] + 1 == rows.size
    dof_index = assembly.element_dofs(element_index, dim)
    block_dofs = np.concatenate((dof_index, assembly.element_dofs(parts.index, dim))) \
        if len(parts) else dof_index
    pattern = assembly.make_pattern(block_dofs, target, coef)
    norm2 = np.bincount(target[rows], weights=coef[rows] ** 2, minlength=pattern.n_red)
    for arr in (q_fixed, rows, dof_index, block_dofs, prescribed_dofs, norm2):
        arr.setflags(write=False)
    return dict(prescribed=prescribed, prescribed_dofs=prescribed_dofs, target=target,
                coef=coef, q_fixed=q_fixed, T=T, Tt=T.T.tocsr(), pattern=pattern,
                free_rows=rows, pattern_is_selection=selection,
                free_slice=slice(int(rows[0]), int(rows[-1]) + 1) if contiguous else None,
                dof_index=dof_index, block_dofs=block_dofs, chain=chain,
                column_norms=norm2 if ties else None,
                linear_solver=linear.choose(pattern))


def _part_mass(parts, dim: int, width: int) -> np.ndarray:
    """Mass blocks (n_parts, width, width) of the parts: ``m I`` for point masses."""
    out = np.zeros((len(parts), width, width))
    out[np.arange(parts.masses.size), :dim, :dim] = parts.masses[:, None, None] * np.eye(dim)
    return out


def _maps(element, tab, material, parts, dim, n_dof) -> dict:
    """Line-load map ``int S^T dx`` and gravity map ``int rho A S^T dx + sum m`` (n_dof, dim)."""
    ints = element.line_integrals(tab)                         # (ne, n_vectors_e)
    rho_a = element.areal_density(material)
    dofs_e = assembly.element_dofs(tab["element_index"], dim)
    line, grav = np.zeros((n_dof, dim)), np.zeros((n_dof, dim))
    for axis in range(dim):  # load along `axis` acts on the DOFs of that axis
        np.add.at(line[:, axis], dofs_e[:, axis::dim], ints)
        np.add.at(grav[:, axis], dofs_e[:, axis::dim], rho_a[:, None] * ints)
        np.add.at(grav[:, axis], 2 * dim * parts.mass_nodes + axis, parts.masses)
    return dict(line_map=line, gravity_map=grav)


def assemble(element, strain, mesh, material: dict, supports: dict, parts, ties=()) -> dict:
    """All fields of a Model but the user-facing scalars (see :func:`ancf_model.build_model`).

    ``material`` maps the names of :data:`MATERIAL` to per-element arrays.
    """
    dim = element.dim
    q0 = mesh.coordinates()
    tab = element.tables(mesh)
    x = tab["G"] @ q0.reshape(-1, dim)[tab["element_index"]]
    eps0, k0 = element.reference(x, strain, mesh)
    lay = _layout(mesh, q0, dim, supports, tab["element_index"], parts, tuple(ties))
    const = element.constants(material, tab["w"], eps0, k0)
    me = element.mass(tab, const["rho_a_w"])
    blocks = np.concatenate((me, _part_mass(parts, dim, me.shape[1]))) if len(parts) else me
    maps = _maps(element, tab, material, parts, dim, q0.size)
    length = element.length_scale(mesh)
    material = {k: np.asarray(v, dtype=float).copy() for k, v in material.items()}
    for arr in (q0, eps0, k0, *material.values(), *maps.values(),
                *(v for v in const.values() if isinstance(v, np.ndarray)),
                *(v for v in tab.values() if isinstance(v, np.ndarray))):
        arr.setflags(write=False)
    return dict(element=element, strain=strain, mesh=mesh,
                supports=tuple(sorted(supports.items())), q0=q0, eps0=eps0, k0=k0,
                constants=const, material=material, parts=parts, ties=tuple(ties),
                mass_matrix=assembly.global_csr(blocks, lay["block_dofs"], q0.size),
                mass_elements=blocks, length=length,
                force_scale=element.force_scale(material, length),
                **maps, **lay, **tab)
