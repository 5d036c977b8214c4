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


def code_changes(old, new):
    """What differs between the code of two :func:`provenance` dicts (a missing key counts as
    different), as "key: old -> new; ..."; empty if nothing does."""
    return "; ".join(f"{key}: {old.get(key, 'unknown')} -> {new.get(key, 'unknown')}"
                     for key in provenance() if old.get(key) != new.get(key))
