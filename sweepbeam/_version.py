from importlib.metadata import PackageNotFoundError, version

import numba

from .kernels.accelerate import KERNEL_SOURCES_DIGEST

try:
    __version__ = version("sweepbeam")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"


def provenance():
    """What code makes a result: the package version alone is not enough (a kernel edit keeps
    it, and so does another Numba, whose compiled loops may round differently).  Checkpoints and
    workers are compared on all three; every Dataset carries them as attributes."""
    return dict(software="sweepbeam " + __version__, kernel_sources_sha256=KERNEL_SOURCES_DIGEST,
                numba_version=numba.__version__)
