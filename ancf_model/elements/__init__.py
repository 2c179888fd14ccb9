"""Element catalogue: metadata plus vectorised kernels per element kind."""
from . import beam2d, beam3d
from .base import STRAIN_MODELS, BeamElement

#: element name -> kernel module (``ELEMENT``, ``bending_energy``, ...)
KERNELS = {"beam2d": beam2d, "beam3d": beam3d}

__all__ = ["BeamElement", "KERNELS", "STRAIN_MODELS"]
