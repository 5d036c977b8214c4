"""sweepbeam: flexible beams on a spinning base, by the mode approximation method and the three
formulations it is compared with, swept over whole grids of scenes."""
from .boundaries import trace_boundaries
from .campbell import campbell, critical_speeds
from .classify import classify
from .formulations import FORMULATIONS, build_model
from .integrals import modal_integrals
from .netcdf import open_dataset
from .scenes import (BaseAcceleration, Beam, ConstantSpin, Modes, Ripple, Scene, Slew, SpinUp,
                     TabulatedSpin, paper_example)
from .simulate import INTEGRATORS, simulate
from .status import Status
from .engine import SweepFailed, sweep
from ._version import __version__

__all__ = [
    "BaseAcceleration", "Beam", "ConstantSpin", "FORMULATIONS", "INTEGRATORS", "Modes",
    "Ripple", "Scene", "Slew", "SpinUp", "Status", "TabulatedSpin",
    "SweepFailed", "__version__", "build_model", "campbell", "classify", "critical_speeds",
    "modal_integrals", "open_dataset", "paper_example", "simulate", "sweep", "trace_boundaries",
]
