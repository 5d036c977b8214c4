"""A sweep of distinct scenes against SciPy's best setting, side by side in one run (issue 23 item 8).

Two grids of 4096 scenes of example 1's beam (cantilever, t_end 30 s), each swept whole by
``sweepbeam.sweep`` with the fastest fixed setting (proposed, condensed axial modes, the exponential
RK4 at dt = 0.15 s, specialized kernels), one worker, warm (kernels compiled):

- distinct: Omega_s 3-9 rad/s (64) x T_s 10-27.5 s (8) x L 9-10.75 m (8), every (Omega_s, L) its
  own propagators and step frequencies (512 of them; scenes differing only in T_s share them);
- README: Omega_s 5.5-6.5 rad/s (64) x T_s 14-16 s (64), L = 10 m (64 distinct propagators).

Each timed sweep shifts L by a relative 1e-9 times its repeat, so that it is a grid never seen
before (nothing remembered from an earlier repeat).  SciPy: the whole ``solve_scene`` call of
example 1 over 30 s at its best setting (Radau, rtol 1e-2, analytic Jacobian; sweeps/
bench_whole_calls.py finds it).  Rounds alternate SciPy and the two sweeps; each figure is the
best of its rounds, so that the ratios come from one run on the same machine.

    python sweeps/bench_distinct.py              # about 2 min
    python sweeps/bench_distinct.py --breakdown  # also where a sweep's time goes, per scene
    python sweeps/bench_distinct.py --write-docs # and its section of docs/benchmarks.md
"""
import argparse
import functools

import sweepbeam as sb

import _harness as harness

T_END = 30.0
ROUNDS = 3
SETTING = dict(support="cantilever", formulations=["proposed"], t_end=T_END, axial="condensed",
               integrator="etdrk4", dt=0.15, specialize=True)
GRIDS = {
    "distinct": lambda shift: dict(omega_s=dict(start=3.0, stop=9.0, num=64),
                                   T_s=dict(start=10.0, stop=27.5, num=8),
                                   L=dict(start=9.0 * shift, stop=10.75 * shift, num=8)),
    "README": lambda shift: dict(omega_s=dict(start=5.5, stop=6.5, num=64),
                                 T_s=dict(start=14.0, stop=16.0, num=64), L=10.0 * shift),
}
SCIPY = dict(method="Radau", rtol=1e-2)


def sweep_seconds(grid, repeat):
    """(s a scene, kernel s a scene) of one whole sweep of ``grid``, one worker."""
    config = dict(SETTING, grid=GRIDS[grid](1.0 + 1e-9 * repeat))
    run = harness.time_sweep(config, warm=False)
    assert run.ok == run.scenes, "a scene did not run to its end"
    return run.per_scene, run.kernel / run.scenes


def scipy_seconds():
    return harness.time_baseline(sb.paper_example(1, t_end=T_END), repeats=1, **SCIPY).best


# The parts of a sweep timed by --breakdown: (module, attribute, label); the client's and the
# task's (the worker's thread) wall times, summed over the sweep.
PARTS = (("sweepbeam.engine._plan", "ScenePlan.__init__", "plan (client)"),
         ("sweepbeam.engine._plan", "ScenePlan._plan_steps", "  its step frequencies"),
         ("sweepbeam.engine._plan", "ScenePlan.job", "jobs: Scenes, kernel inputs (client)"),
         ("sweepbeam.modal", "batch_propagators", "task: propagators"),
         ("sweepbeam.modal", "integrate_batch", "task: kernel (integrate_batch)"),
         ("sweepbeam.engine._dataset", "SceneResults.store", "results kept (client)"),
         ("sweepbeam.engine._dataset", "SceneResults.to_dataset", "Dataset (client)"))


def timed_parts():
    """Wrap PARTS with clocks; returns the dict they add their seconds to."""
    import importlib

    totals = {}
    for module, attribute, label in PARTS:
        owner = importlib.import_module(module)
        *path, name = attribute.split(".")
        for step in path:
            owner = getattr(owner, step)
        inner = getattr(owner, name)

        def timed(*args, _inner=inner, _label=label, **kwargs):
            started = harness.CLOCK()
            try:
                return _inner(*args, **kwargs)
            finally:
                totals[_label] = totals.get(_label, 0.0) + harness.CLOCK() - started
        setattr(owner, name, functools.wraps(inner)(timed))
    return totals


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--breakdown", action="store_true",
                        help="time the parts of each sweep (the clocks add a little)")
    parser.add_argument("--rounds", type=int, default=ROUNDS)
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("distinct", "A sweep of distinct scenes against SciPy's best",
                            script=__file__, argv=argv)
    totals = timed_parts() if args.breakdown else None
    # warm: compile or load the kernels, and SciPy's first call
    sb.sweep(dict(SETTING, grid=GRIDS["distinct"](1.0)), workers=1, progress=False,
             omega_s=6.0, T_s=15.0, L=10.0)
    scipy_seconds()
    best = {}
    for repeat in range(1, args.rounds + 1):
        best["scipy"] = min(best.get("scipy", float("inf")), scipy_seconds())
        for grid in GRIDS:
            if totals is not None:
                totals.clear()
            whole, kernel = sweep_seconds(grid, repeat)
            if whole < best.get(grid, (float("inf"),))[0]:
                best[grid] = (whole, kernel, dict(totals or {}))
    scipy = best["scipy"]
    report.line(f"SciPy {SCIPY['method']} rtol {SCIPY['rtol']:g}, example 1 over {T_END:g} s: "
                f"{scipy * 1e3:.1f} ms a scene (best of {args.rounds}).")
    table = report.table(["grid (4096 scenes, 1 worker)", "whole sweep (ms a scene)",
                          "kernel (ms a scene)", "SciPy's best / sweepbeam"])
    for grid in GRIDS:
        whole, kernel, _ = best[grid]
        table.row(grid, f"{whole * 1e3:.3f}", f"{kernel * 1e3:.3f}", f"{scipy / whole:.0f}x")
    for grid in GRIDS:
        parts = best[grid][2]
        if parts:
            block = "\n".join(f"{label:40s} {seconds / 4096 * 1e3:.3f} ms a scene"
                               for label, seconds in parts.items())
            report.block(f"{grid} grid, where the time goes:\n{block}")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
