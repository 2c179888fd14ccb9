"""Beam meshes as arrays: a chain of nodes with positions, slopes, lengths.

Node ``k`` and ``k + 1`` bound element ``k``; node 0 is the root, the last
node the tip.  Element reference lengths are arc lengths of the reference
Hermite curve, so the material coordinate is the reference arc length.
"""
from dataclasses import dataclass

import numpy as np

from .elements.base import hermite
from .quadrature import gauss_unit


@dataclass(frozen=True)
class BeamMesh:
    """Reference geometry of a beam.

    Attributes
    ----------
    positions : ndarray, shape (n_nodes, dim)
        Reference nodal positions [m].
    slopes : ndarray, shape (n_nodes, dim)
        Reference slope vectors ``dr/dx`` (unit vectors for an unstretched
        reference) [1].
    lengths : ndarray, shape (n_elements,)
        Element reference arc lengths [m].
    """

    positions: np.ndarray
    slopes: np.ndarray
    lengths: np.ndarray

    @property
    def n_nodes(self) -> int:
        return self.positions.shape[0]

    @property
    def n_elements(self) -> int:
        return self.lengths.shape[0]

    @property
    def dim(self) -> int:
        return self.positions.shape[1]

    def coordinates(self) -> np.ndarray:
        """Reference coordinate vector ``q0``, node-major ``[r, r']``."""
        return np.stack((self.positions, self.slopes), axis=1).ravel()


def _arc_lengths(positions, slopes, n_iter: int = 50) -> np.ndarray:
    """Arc lengths ``l`` of the Hermite curves, solving ``l = arc(l)``."""
    xi, w = gauss_unit(8)
    chords = np.sqrt(np.sum((positions[1:] - positions[:-1]) ** 2, axis=1))
    lengths = chords.copy()
    for _ in range(n_iter):
        d1 = hermite(xi, lengths, 1)  # d/dx; times l gives d/dxi
        e = np.stack((positions[:-1], slopes[:-1], positions[1:], slopes[1:]), axis=1)
        dr = np.einsum("egi,eid->egd", d1, e) * lengths[:, None, None]
        new = np.sqrt(np.sum(dr * dr, axis=-1)) @ w
        if np.allclose(new, lengths, rtol=1e-15, atol=0.0):
            return new
        lengths = new
    return lengths


def straight_mesh(length: float, n_elements: int, origin, direction) -> BeamMesh:
    """Uniform straight beam from ``origin`` along the unit ``direction``."""
    origin = np.asarray(origin, dtype=float)
    direction = np.asarray(direction, dtype=float)
    direction = direction / np.sqrt(direction @ direction)
    s = np.linspace(0.0, length, n_elements + 1)
    positions = origin + s[:, None] * direction
    slopes = np.tile(direction, (n_elements + 1, 1))
    lengths = np.full(n_elements, length / n_elements)
    return BeamMesh(positions, slopes, lengths)


def mesh_from_nodes(positions, slopes) -> BeamMesh:
    """Mesh through given nodes and slopes; lengths are Hermite arc lengths."""
    positions = np.array(positions, dtype=float)
    slopes = np.array(slopes, dtype=float)
    return BeamMesh(positions, slopes, _arc_lengths(positions, slopes))
