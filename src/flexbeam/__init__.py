"""flexbeam: flexible beams undergoing large overall motion, by the AIGC approach.

Public surface: Beam, ModalBasis, PrescribedMotion (ChainStep, Law) or FreeBase (BaseLoad), Model,
simulate, Settings.
"""
from .beam import Beam
from .free_base import BaseLoad, FreeBase
from .integrators import METHODS, Settings
from .model import Model
from .modes import ModalBasis
from .motion import ChainStep, Law, PrescribedMotion
from .simulation import Result, simulate

__version__ = "0.1.0"
__all__ = ["Beam", "ModalBasis", "PrescribedMotion", "ChainStep", "Law", "FreeBase", "BaseLoad", "Model", "simulate",
           "Settings", "Result", "METHODS"]
