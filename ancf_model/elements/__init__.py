"""Element catalogue: element objects by name (metadata, tables, law, mass)."""
from . import beam2d, beam3d
from .base import STRAIN_MODELS
from .beam import BeamElement

#: element name -> element object (see :mod:`ancf_model.elements.beam`)
ELEMENTS = {"beam2d": BeamElement("beam2d", 2, beam2d),
            "beam3d": BeamElement("beam3d", 3, beam3d)}

__all__ = ["BeamElement", "ELEMENTS", "STRAIN_MODELS"]
