"""Whether a chosen model runs kernels compiled for its mode counts: when the steps to run save
more than a compilation costs, or when the compiled loop is there already."""
from functools import lru_cache

from .._compat import cached_signatures
from ._choice import ELASTICA, EXACT

# A cold compilation of the loop specialized for one mode set, by axial model (s), and what it
# saves per RK4 step (s): a specialized loop pays after ~2e7 condensed or ~1e7 dynamic steps,
# hours of one scene, so a call specializes on its workload alone only for very long runs, and
# otherwise where the loop is compiled already.  The compilation and the kernel stretch alike on
# a loaded machine, so their ratio, which is what the rule reads, holds.  Measured by
# `NUMBA_CACHE_DIR=$(mktemp -d) python sweeps/bench_auto.py --compile-cost` (docs/auto.md).
COMPILE_COST = {"condensed": 100.0, "dynamic": 45.0}
SPECIALIZED_SAVING_PER_STEP = 5e-6


def specialized_loop_ready(choice, support, lanes=False):
    """True if the loop compiled for the choice's mode counts is loaded in this process or in
    the disk cache (then it costs a load, not a compilation): the one-scene loop of a simulate
    call, or with ``lanes`` the loop a sweep's batches run (kernels/lanes.py for the RK4
    schemes, sweepbeam/engine/_batch.py).  Remembered per process: a loop found stays found."""
    return _in_cache(support, choice.formulation, choice.modes, choice.axial, choice.integrator,
                     lanes)


@lru_cache(maxsize=None)
def _in_cache(support, formulation, modes, axial, integrator, lanes):
    import numba

    from ..formulations import build_model
    from ..kernels import batch
    from ..modal import INTEGRATORS

    model = build_model(support, formulation, *modes, True, axial=axial, specialize=True)
    width = batch.LANES if lanes else 0
    drive, _ = batch.compiled_loop(model, INTEGRATORS[integrator], max(width, 1), width)
    # A loop compiled for these counts has the model's type (its constant loop lengths) first
    # in its first argument, the tuple the driver borrows; matching on that alone keeps this
    # check independent of the driver's other arguments.
    model_type = numba.typeof(model)
    return any(sig[0].types[0] == model_type for sig in cached_signatures(drive))


def should_specialize(choice, support, n_steps, lanes=False):
    """Compile for the mode counts when the steps to run save more than a compilation costs, or
    when the compiled loop is there already (the exact beam has one loop: never); ``lanes``:
    the loop of a sweep's batches (specialized_loop_ready).  The elastica auto chooses runs its
    generic loop: a specialized one is a compilation per mode count and quadrature (tens of
    seconds) for about a fifth off its kernel (17 against 14 ms on a 30 s large-swing scene,
    sweeps/bench_elastica.py's), which no single scene's steps repay."""
    if choice.formulation in (EXACT, ELASTICA):
        return False
    if n_steps * SPECIALIZED_SAVING_PER_STEP > COMPILE_COST[choice.axial]:
        return True
    return specialized_loop_ready(choice, support, lanes)
