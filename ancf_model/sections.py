"""Cross-section properties of solid rectangles and circular tubes.

The beam builders take the area ``A`` [m^2] and the second moment of area
``I`` [m^4] of the cross-section (``area=``, ``second_moment=``).  These
helpers compute them for the common sections, e.g.::

    s = am.rectangle(0.01, 0.002)
    am.straight_beam("beam2d", ..., area=s.area, second_moment=s.second_moment)

Axes: the section lies in the (y, z) plane of the beam's local frame; the
planar beam (``beam2d``) bends in the (x, y) plane, i.e. about z, so its
``second_moment`` is ``I_z``.  ``beam3d`` (no torsion) uses one bending
stiffness for both directions: give it the smaller of ``I_y``, ``I_z``
(:attr:`Section.second_moment` is ``I_z``; both are :attr:`Section.I_y`,
:attr:`Section.I_z`).
"""
import math
from dataclasses import dataclass

from .validation import positive

__all__ = ["Section", "rectangle", "tube"]


@dataclass(frozen=True)
class Section:
    """Area and second moments of a cross-section.

    Attributes
    ----------
    area : float
        ``A`` [m^2].
    I_y : float
        Second moment about the local y axis [m^4] (bending in the x-z plane).
    I_z : float
        Second moment about the local z axis [m^4] (bending in the x-y plane,
        the plane of ``beam2d``).
    polar : float
        Polar moment ``I_y + I_z`` [m^4].
    """

    area: float
    I_y: float
    I_z: float

    @property
    def second_moment(self) -> float:
        """``I_z`` [m^4]: the ``second_moment`` of the planar beam."""
        return self.I_z

    @property
    def polar(self) -> float:
        """Polar second moment ``I_y + I_z`` [m^4]."""
        return self.I_y + self.I_z


def rectangle(b: float, h: float) -> Section:
    """Solid rectangle of width ``b`` (along z) and height ``h`` (along y).

    Parameters
    ----------
    b : float
        Width [m], > 0 (out of the bending plane of ``beam2d``).
    h : float
        Height [m], > 0 (in the bending plane of ``beam2d``).

    Returns
    -------
    Section
        ``A = b h``, ``I_z = b h^3 / 12`` (``second_moment``),
        ``I_y = h b^3 / 12``.
    """
    b, h = positive("b", b, "m"), positive("h", h, "m")
    return Section(area=b * h, I_y=h * b**3 / 12.0, I_z=b * h**3 / 12.0)


def tube(d_out: float, d_in: float = 0.0) -> Section:
    """Circular tube (``d_in = 0``: a solid round bar).

    Parameters
    ----------
    d_out : float
        Outer diameter ``D`` [m], > 0.
    d_in : float
        Inner diameter ``d`` [m], 0 <= d < D.

    Returns
    -------
    Section
        ``A = pi (D^2 - d^2) / 4``, ``I_y = I_z = pi (D^4 - d^4) / 64``.
    """
    d_out = positive("d_out", d_out, "m")
    d_in = positive("d_in", d_in, "m", allow_zero=True)
    if d_in >= d_out:
        raise ValueError(f"d_in must be smaller than d_out = {d_out!r} m, got {d_in!r}")
    second = math.pi * (d_out**4 - d_in**4) / 64.0
    return Section(area=math.pi * (d_out**2 - d_in**2) / 4.0, I_y=second, I_z=second)
