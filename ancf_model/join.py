"""Several bodies in one model: :func:`join`.

``am.join(model_a, model_b, pairs, kind="hinge" | "rigid")`` builds one
model from two: the nodes of ``model_b`` are numbered after those of
``model_a`` (node ``j`` of b becomes ``n_a + j``), the element, support,
attachment and tie lists are concatenated, and each pair ``(node_a,
node_b)`` is joined:

* ``"hinge"``: the two nodes share their position coordinates (a pin
  joint; in 3D a spherical joint), their slopes stay independent;
* ``"rigid"``: they also share the slope, ``r'_b = s r'_a`` with the ratio
  ``s = |r'_b0| / |r'_a0|`` of the reference slopes, which must be
  parallel (a straight or smooth connection; an angled rigid joint would
  need a rotation that a gradient-deficient element cannot carry in 3D,
  and is refused).

A joint is a tie in the constraint map ``q = q_fixed + T z``: both rows
map to the same free coordinate, so the joint transmits forces (and, if
rigid, the generalized slope forces: moments) exactly, with no penalty.
The joined nodes must coincide in the reference configuration.  Node
``b`` of a pair must be free in ``model_b`` (its support is ``model_a``'s
node's); joining at prescribed nodes is refused.

Node sets: ``"root"`` is ``model_a``'s root, ``"tip"`` ``model_b``'s tip,
and every body's ends stay reachable as ``"body<i>.root"`` and
``"body<i>.tip"`` (bodies numbered from 0 in joining order).  Both models
must have the same element type and strain model; their material may
differ (``Model.material`` holds it per element).
"""
import numpy as np

from . import attachments as parts_mod
from .constraints import Prescribed
from .mesh import BeamMesh, one_node
from .model import Model, from_parts

KINDS = ("hinge", "rigid")


def _body_sets(model) -> dict:
    """A model's node sets under ``"body<i>."`` names (its own if it has them)."""
    sets = model.mesh.node_sets
    if any(k.startswith("body") for k in sets):
        return {k: v for k, v in sets.items() if k.startswith("body")}
    return {f"body0.{k}": v for k, v in sets.items()}


def _merged_sets(a, b, n_a) -> dict:
    sets_a, sets_b = _body_sets(a), _body_sets(b)
    n_bodies = len({k.split(".")[0] for k in sets_a})
    out = dict(sets_a)
    for key, nodes in sets_b.items():
        body, name = key.split(".", 1)
        out[f"body{int(body[4:]) + n_bodies}.{name}"] = np.asarray(nodes) + n_a
    out["root"] = np.asarray(a.mesh.node_sets["root"])
    out["tip"] = np.asarray(b.mesh.node_sets["tip"]) + n_a
    return out


def _check_compatible(a, b) -> None:
    for model, name in ((a, "model_a"), (b, "model_b")):
        if not isinstance(model, Model):
            raise ValueError(f"{name} must be an ancf_model.Model, got {type(model).__name__}")
    if a.element.name != b.element.name or a.strain != b.strain:
        raise ValueError(f"join needs one element type and strain model, got "
                         f"{a.element.name}/{a.strain} and {b.element.name}/{b.strain}")


def _ties(a, b, pairs, kind) -> list:
    """``(node_b, node_a, kind, scale)`` of the new joints, node_b renumbered."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    pairs = list(pairs)
    if not pairs:
        raise ValueError("pairs must name at least one (node_a, node_b) pair")
    supports_b, n_a, out = dict(b.supports), a.n_nodes, []
    prescribed_a = {n for n, k in a.supports if isinstance(k, Prescribed)}
    for pair in pairs:
        if len(pair) != 2:
            raise ValueError(f"pairs must hold (node_a, node_b) pairs, got {pair!r}")
        na, nb = one_node(pair[0], a.mesh, "node_a"), one_node(pair[1], b.mesh, "node_b")
        if supports_b.get(nb, "free") != "free":
            raise ValueError(f"node_b {pair[1]!r} (node {nb} of model_b) has the support "
                             f"{supports_b[nb]!r}; a joined node of model_b must be free "
                             "(it takes the support of model_a's node)")
        if na in prescribed_a:
            raise ValueError(f"node_a {pair[0]!r} is driven (Prescribed): joining at a "
                             "prescribed node is not available")
        scale = _check_coincident(a, b, na, nb, kind)
        out.append((n_a + nb, na, kind, scale))
    return out


def _check_coincident(a, b, na, nb, kind) -> float:
    """The slope ratio of a joint; ValueError unless the nodes coincide (and, if rigid,
    the reference slopes are parallel)."""
    pa, pb = a.mesh.positions[na], b.mesh.positions[nb]
    scale = max(a.length, b.length)
    if np.linalg.norm(pa - pb) > 1e-9 * scale:
        raise ValueError(f"joined nodes must coincide in the reference configuration: "
                         f"node {na} of model_a at {pa.tolist()}, node {nb} of model_b at "
                         f"{pb.tolist()} [m]")
    if kind == "hinge":
        return 1.0
    sa, sb = a.mesh.vectors[na, 0], b.mesh.vectors[nb, 0]
    ratio = np.linalg.norm(sb) / np.linalg.norm(sa)
    if np.linalg.norm(sb - ratio * sa) > 1e-12 * np.linalg.norm(sb):
        raise ValueError(f"a rigid joint needs parallel reference slopes, got {sa.tolist()} "
                         f"(model_a node {na}) and {sb.tolist()} (model_b node {nb}); "
                         "use kind='hinge' or a reference with a smooth connection")
    return float(ratio)


def join(model_a, model_b, pairs, kind: str = "hinge") -> Model:
    """One model of two bodies joined at node pairs (see the module docstring).

    Parameters
    ----------
    model_a, model_b : Model
        The bodies; same element type and strain model.
    pairs : sequence of (node_a, node_b)
        Node indices (negative: from the end) or node-set names of each
        model, e.g. ``[("tip", "root")]`` for end-to-end.
    kind : {"hinge", "rigid"}
        Shared position (default), or shared position and slope.

    Returns
    -------
    Model
        Node ``j`` of ``model_b`` is node ``model_a.n_nodes + j``.
    """
    _check_compatible(model_a, model_b)
    ties = _ties(model_a, model_b, pairs, kind)
    n_a, a, b = model_a.n_nodes, model_a.mesh, model_b.mesh
    mesh = BeamMesh(np.concatenate((a.positions, b.positions)),
                    np.concatenate((a.vectors, b.vectors)),
                    np.concatenate((a.connectivity, b.connectivity + n_a)),
                    _merged_sets(model_a, model_b, n_a),
                    np.concatenate((a.lengths, b.lengths)))
    material = {k: np.concatenate((model_a.material[k], model_b.material[k]))
                for k in model_a.material}
    supports = dict(model_a.supports)
    supports.update({n + n_a: kind_b for n, kind_b in model_b.supports})
    for node_b, _, _, _ in ties:  # joined nodes carry model_a's support only
        supports.pop(node_b, None)
    parts = parts_mod.concatenate(model_a.parts, parts_mod.offset(model_b.parts, n_a))
    old_ties = list(model_a.ties) + [(nb + n_a, na + n_a, k, s) for nb, na, k, s in model_b.ties]
    return from_parts(model_a.element, model_a.strain, mesh, material, supports, parts,
                      model_a.attachments + model_b.attachments, old_ties + ties)
