"""auto's decisions for a batch of scenes, where the batch runs: inside the sweep's dask task.

Every scene's decision is its flow (sweepbeam/auto/_flow.py), the same as ``simulate``'s; here
the flows advance in lockstep, and each round's requests run grouped by model, one kernel call
per model (the main runs, the shadows, the escalations).  A scene the atlas cannot decide (its
numbers outside the atlas, its escalations exhausted) is decided by runs (``decide``), alone,
and its chosen model then runs here like the others.  Results per scene: the kernels' outputs
of its chosen run, what it chose and its estimate.
"""
import time
from collections import defaultdict

import numpy as np

from .. import elastica
from ..body import body_of
from ..exact import build_mesh, integrate_exact
from ..formulations import build_model
from ..kernels.batch import N_SUMMARY
from ..modal import integrate_scenes
from ._attrs import estimate_values
from ._choice import ELASTICA, EXACT
from ._estimates import estimate, oscillating_share
from ._flow import Run, atlas_flow, stride
from ._search import decide
from ._specialize import should_specialize


def _peak(u2):
    size = np.abs(u2)
    peak = size.max() if size.size else 0.0
    if np.isnan(peak):  # a diverged run's NaN tail: the peak of what it ran, if anything
        return float(np.nanmax(size)) if np.isfinite(size).any() else np.inf
    return float(peak)


# The per-scene kernel inputs (sweepbeam/modal.kernel_inputs) a runner reads of a batch's job.
KERNEL_INPUTS = ("c_axial", "c_bending", "L", "drive", "table", "omega_max")


class _Runner:
    """Runs choices on subsets of one batch's scenes (one body: the plan groups by it)."""

    def __init__(self, scenes, inputs, output_interval, constant_strain=True):
        self.scenes, self.inputs = scenes, inputs
        self.support = scenes[0].support
        self.body = body_of(scenes[0])
        self.output_interval, self.t_end = output_interval, scenes[0].t_end
        self.constant_strain = constant_strain
        self.kernel_time = np.zeros(len(scenes))  # every run's clock, per scene

    def run(self, choice, index):
        """The outputs (arrays over ``index``) of ``choice`` on those scenes, histories kept:
        one sample per output interval, or per step for a step past it (simulate's rule), and
        the sample interval (s) as ``interval``."""
        index = np.asarray(index)
        # the table of spline pieces is the batch's: every scene's row indexes into it
        sub = {name: (self.inputs[name] if name == "table" else self.inputs[name][index])
               for name in KERNEL_INPUTS}
        n = index.size
        h = np.full(n, float(choice.dt))
        every = stride(choice.dt, self.output_interval)
        strides = np.full(n, every, np.int64)
        interval = choice.dt * every
        # the ladder's steps end at t_end: a whole number of samples
        n_out = int(round(self.t_end / interval)) + 1
        if choice.formulation == EXACT:
            mesh = build_mesh(self.support, choice.elements, body=self.body)
            out = integrate_exact(mesh, sub["c_axial"], sub["c_bending"], sub["drive"],
                                  sub["table"], h, strides, sub["L"], n_out, record=True)
        elif choice.formulation == ELASTICA:  # modes: (mode count, Gauss points)
            model = elastica.build_model(*choice.modes, self.body, bool(choice.specialize))
            out = elastica.integrate_elastica(
                model, sub["c_axial"], sub["c_bending"], sub["drive"], sub["table"], h,
                strides, sub["L"], n_out, record=True, integrator=choice.integrator,
                omega_max=sub["omega_max"], body=self.body)
        else:
            steps = n * self.scenes[0].t_end / choice.dt
            specialize = should_specialize(choice, self.support, steps, lanes=True)
            model = build_model(self.support, choice.formulation, *choice.modes,
                                self.constant_strain, axial=choice.axial, specialize=specialize,
                                body=self.body)
            out = integrate_scenes(model, choice.integrator, self.support, choice.formulation,
                                   choice.modes, self.constant_strain, self.body, sub, h,
                                   strides, n_out, True)
        self.kernel_time[index] += out["kernel_time"]
        return dict(out, interval=interval)


def decide_batch(scenes, inputs, tolerance, max_dt, output_interval, n_out, record):
    """Decide and run every scene of a batch (sweepbeam Scenes of one support and body, their
    kernel inputs ``inputs``, sweepbeam/modal.kernel_inputs): returns the kernel outputs of each
    scene's chosen run (summary, status, steps, kernel_time; u2_probe and u1_probe with n_out
    samples where ``record``, which needs max_dt at most the output interval, so that every
    run samples on it) and its decision (``model``, ``dt``, ``stride``,
    ``decision_kernel_time`` the other runs' clock, and the estimate's parts, estimate_values)."""
    if record and max_dt > output_interval * (1 + 1e-9):
        raise ValueError("histories on the output interval need max_dt <= output_interval")
    started = time.perf_counter()
    runner = _Runner(scenes, inputs, output_interval)
    n = len(scenes)
    flows = [atlas_flow(scene, tolerance, max_dt, output_interval) for scene in scenes]
    runs = {}  # (scene, choice) -> (Run, row of its outputs)
    results = [None] * n
    pending = {}
    for i, flow in enumerate(flows):
        try:
            pending[i] = next(flow)
        except StopIteration as stop:
            results[i] = stop.value
    while pending:
        groups = defaultdict(list)
        for i, choice in pending.items():
            if (i, choice) not in runs:
                groups[choice].append(i)
        for choice, index in groups.items():
            out = runner.run(choice, index)
            for k, i in enumerate(index):
                u2 = out["u2_probe"][k]
                runs[i, choice] = (Run(u2, _peak(u2), int(out["status"][k]) == 0,
                                       out["interval"]),
                                   {name: value[k] for name, value in out.items()
                                    if isinstance(value, np.ndarray) and value.shape[:1] == (len(index),)})
        advanced = {}
        for i, choice in pending.items():
            try:
                advanced[i] = flows[i].send(runs[i, choice][0])
            except StopIteration as stop:
                results[i] = stop.value
        pending = advanced
    chosen = [None] * n
    for i, result in enumerate(results):
        if result is not None:
            decision, main, est = result
            chosen[i] = (decision.choice, est,
                         next(row for (j, c), (run, row) in runs.items() if j == i and run is main))
    # The scenes the atlas could not decide: by runs, alone; their chosen run then here.
    for i in [i for i, c in enumerate(chosen) if c is None]:
        decision, _, _ = decide(scenes[i], tolerance, max_dt, output_interval)
        out = runner.run(decision.choice, [i])
        row = {name: value[0] for name, value in out.items()
               if isinstance(value, np.ndarray) and value.shape[:1] == (1,)}
        est = estimate(scenes[i], None, decision, "this run's own decision",
                       _peak(row["u2_probe"]),
                       oscillating_share(scenes[i], row["u2_probe"], out["interval"]))
        chosen[i] = (decision.choice, est, row)
    return _assemble(chosen, runner, n_out, record, tolerance, time.perf_counter() - started)


def _assemble(chosen, runner, n_out, record, tolerance, seconds):
    n = len(chosen)
    n_hist = n_out if record else 0
    out = dict(summary=np.empty((n, N_SUMMARY)), status=np.empty(n, np.int8),
               steps=np.empty(n, np.int64), kernel_time=np.empty(n),
               u2_probe=np.empty((n, n_hist)), u1_probe=np.empty((n, n_hist)),
               model=np.empty(n, dtype=object), dt=np.empty(n), stride=np.empty(n, np.int64))
    values = defaultdict(lambda: np.empty(n))
    for i, (choice, est, row) in enumerate(chosen):
        for name in ("summary", "status", "steps", "kernel_time"):
            out[name][i] = row[name]
        if record:
            out["u2_probe"][i], out["u1_probe"][i] = row["u2_probe"], row["u1_probe"]
        out["model"][i] = choice.name
        out["dt"][i] = choice.dt
        out["stride"][i] = stride(choice.dt, runner.output_interval)
        for name, value in estimate_values(est, tolerance).items():
            values[name][i] = value
    out.update(values)
    out["model"] = out["model"].astype(str)
    out["decision_kernel_time"] = runner.kernel_time - out["kernel_time"]
    out["decision_seconds"] = np.full(n, seconds / max(n, 1))
    return out
