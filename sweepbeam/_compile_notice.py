"""One line on stderr before a simulate call compiles a step loop that neither the process nor
Numba's disk cache holds, so that a first call's minute of silence is explained.

The estimates are what a cold compilation took from an empty ``NUMBA_CACHE_DIR`` (Numba 0.68.1,
2 cores): the generic condensed RK4 loop of the first default ``simulate(paper_example(1))``
12 s on an idle machine, 14 s of CPU and 50-90 s of wall time under a load of 6-12
(sweeps/bench_cold_start.py); loops compiled for their mode counts 45 s (dynamic) to 100 s
(condensed; sweepbeam/auto/_specialize.COMPILE_COST).
"""
import sys

import numba

from ._compat import cached_signatures
from .kernels import batch
from .kernels.model import is_condensed

SCHEMES = {batch.RK4: "RK4", batch.NEWMARK: "Newmark", batch.ETDRK4: "exponential RK4"}
ESTIMATES = {False: "about 15 s (longer on a busy machine)", True: "one to two minutes"}

# The loops (scheme, condensed, mode counts of a specialized model) known compiled or announced in
# this process: each is looked up on disk once, and announced at most once.
_KNOWN = set()


def announce_compilation(model, method):
    """Print the line if the one-scene loop that kernels/batch.integrate_batch runs ``model``
    through with integrator ``method`` is compiled neither in this process nor on disk."""
    counts = tuple(len(c) for c in model.counts)
    key = (int(method), bool(is_condensed(model)), counts)
    if key in _KNOWN:
        return
    _KNOWN.add(key)
    loop, _ = batch.compiled_loop(model, method, 1)
    model_type = numba.typeof(model)
    # A loop's first argument is the tuple it borrows, the model first (kernels/batch.py).
    if any(sig and sig[0].types[0] == model_type for sig in cached_signatures(loop)):
        return
    axial = "condensed axial modes" if key[1] else "axial inertia"
    modes = f"compiled for modes {counts}" if counts else "generic mode counts"
    print(f"sweepbeam: compiling the {SCHEMES.get(key[0], 'step')} loop ({axial}, {modes}), "
          f"{ESTIMATES[bool(counts)]}, once: later calls and processes load it from Numba's "
          f"disk cache", file=sys.stderr, flush=True)
