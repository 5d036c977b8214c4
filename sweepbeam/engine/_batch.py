"""What one dask task runs: a batch of scenes of one formulation through one ``integrate_batch``.

A job is a plain dict of small arrays (cheap to pickle to another process or machine); the worker
rebuilds the modal model from its cached builder, so no model crosses the wire.  Every scene is
integrated from its own inputs only, which is why results do not depend on how scenes are batched.
"""
import numpy as np

from ..drive import drive_rows
from .. import elastica
from ..exact import build_mesh, check_elements, integrate_exact
from ..exponential import batch_propagators
from ..formulations import ELASTICA, EXACT, build_model
from ..kernels import batch as kernel_batch
from ..kernels.batch import N_SUMMARY, integrate_batch
from ..simulate import INTEGRATORS
from .._version import provenance


def kernel_inputs(scenes):
    """The per-scene inputs of the kernels for these Scenes, arrays over the batch: the one
    place where a Scene becomes kernel numbers (the frequency scales, L, and the drive rows of
    the spin and base with the table of their spline pieces, sweepbeam/drive.drive_rows)."""
    drive, table = drive_rows(scenes)
    return dict(c_axial=np.array([s.beam.c_axial for s in scenes]),
                c_bending=np.array([s.beam.c_bending for s in scenes]),
                L=np.array([s.beam.L for s in scenes]), drive=drive, table=table,
                # where the exponential integrator linearizes (sweepbeam/exponential.py)
                omega_max=np.array([s.spin.omega_max for s in scenes]))


def model_of(support, formulation, modes, constant_strain, axial, specialize, body):
    """The modal model of a group of scenes (cached by build_model): the one place where a
    model key becomes a model, for the plan's steps and for the workers.  ``body``:
    sweepbeam.body.body_of of the scenes."""
    return build_model(support, formulation, *modes, bool(constant_strain), axial=axial,
                       specialize=bool(specialize), body=body)


def integrate_job(job):
    """Integrate the scenes of ``job`` and return their outputs (arrays over the batch).

    ``job`` keys: support, formulation, modes, constant_strain, axial, integrator, body (the
    model's, sweepbeam.body.body_of), start, stop (positions), index (the scenes' flat indices), the
    arrays of :func:`kernel_inputs` (the drive rows and their table: sweepbeam/drive.py), dt,
    stride, n_out and record (keep histories); elements (the
    exact formulation's mesh, None for its default).
    """
    if job["formulation"] == EXACT:
        return _integrate_exact_job(job)
    if job["formulation"] == ELASTICA:
        return _integrate_elastica_job(job)
    model = model_of(job["support"], job["formulation"], job["modes"], job["constant_strain"],
                     job["axial"], job.get("specialize", False), job.get("body"))
    n = len(job["L"])
    n_state = 2 * (model.m11.shape[0] + model.m22.shape[0])
    n_hist = job["n_out"] if job["record"] else 0
    out = dict(start=job["start"], stop=job["stop"],
               summary=np.empty((n, N_SUMMARY)), status=np.empty(n, np.int8),
               steps=np.empty(n, np.int64), kernel_time=np.empty(n),
               u2_probe=np.empty((n, n_hist)), u1_probe=np.empty((n, n_hist)))
    # Fresh C-contiguous, writeable copies with fixed dtypes, so that every call hits the one
    # compiled (and cached) signature of integrate_batch that the parent warmed: Numba types a
    # read-only array (as deserialisation may deliver) differently and would compile again.
    f64 = lambda name: np.array(job[name], dtype=np.float64, order="C")  # noqa: E731
    # A specialized RK4 model's batches run in lanes whatever their size (idle lanes pad a
    # small one), so that a sweep compiles one loop per model, not also the one-scene loop for
    # its last, smaller batch (kernels/batch.compiled_loop).  LANES is read here, at the call,
    # so that a change of it (sweeps/bench_lanes.py's lanes against none) reaches the sweep.
    integrate_batch(model, INTEGRATORS[job["integrator"]], f64("c_axial"), f64("c_bending"),
                    f64("drive"), f64("table"), f64("dt"),
                    np.array(job["stride"], dtype=np.int64, order="C"), f64("L"),
                    np.zeros((n, n_state)), int(job["n_out"]), out["u2_probe"], out["u1_probe"],
                    out["summary"], out["status"], out["steps"], out["kernel_time"],
                    lanes=kernel_batch.LANES, propagators=batch_propagators(
                        job["integrator"], job["support"], job["formulation"], job["modes"],
                        job["constant_strain"], job.get("body"), job["c_axial"],
                        job["c_bending"], job["omega_max"], job["dt"]))
    return out


def _integrate_exact_job(job):
    mesh = build_mesh(job["support"], check_elements(job.get("elements")), body=job.get("body"))
    out = integrate_exact(mesh, job["c_axial"], job["c_bending"],
                          job["drive"], job["table"], job["dt"],
                          job["stride"], job["L"], int(job["n_out"]),
                          record=bool(job["record"]))
    for extra in ("iterations", "rotation_peak"):  # not (yet) in the sweep's dataset
        out.pop(extra)
    return dict(out, start=job["start"], stop=job["stop"])


def _integrate_elastica_job(job):
    """An elastica job: ``modes`` holds its (mode count, Gauss points), ``integrator`` its own."""
    model = elastica.build_model(*job["modes"], job.get("body"), specialize=True)
    out = elastica.integrate_elastica(model, job["c_axial"], job["c_bending"], job["drive"],
                                      job["table"], job["dt"], job["stride"], job["L"],
                                      int(job["n_out"]), record=bool(job["record"]),
                                      integrator=job["integrator"], omega_max=job["omega_max"],
                                      body=job.get("body"))
    out.pop("rotation_peak")  # not (yet) in the sweep's dataset
    return dict(out, start=job["start"], stop=job["stop"])


def warm_job(job):
    """Compile (or load from the disk cache) the kernels with a one-scene, one-step copy of
    ``job``; returns the worker's code (sweepbeam version, kernel digest, Numba version) so that
    a cluster's workers can be checked against the parent."""
    # The table stays whole: the first scene's row indexes its pieces in it.
    tiny = {k: (v[:1] if isinstance(v, np.ndarray) and k != "table" else v)
            for k, v in job.items()}
    tiny.update(n_out=2, stride=np.ones(1, np.int64), stop=tiny["start"] + 1)
    integrate_job(tiny)
    return provenance()
