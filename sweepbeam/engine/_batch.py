"""What one dask task runs: a batch of scenes of one formulation through one ``integrate_batch``.

A job is a plain dict of small arrays (cheap to pickle to another process or machine); the worker
rebuilds the modal model from its cached builder, so no model crosses the wire.  Every scene is
integrated from its own inputs only, which is why results do not depend on how scenes are batched.
"""
import os

import numpy as np

from .. import auto, elastica
from ..body import body_of
from ..exact import build_mesh, check_elements, integrate_exact
from ..formulations import ELASTICA, EXACT, build_model
from ..modal import integrate_scenes, kernel_inputs  # noqa: F401 (the plan's inputs)
from .._version import provenance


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
    if job["formulation"] == auto.AUTO:
        out = auto.decide_batch(job["scenes"], job, job["tolerance"], job["max_dt"],
                                job["output_interval"], int(job["n_out"]), job["record"])
        return dict(out, start=job["start"], stop=job["stop"])
    model = model_of(job["support"], job["formulation"], job["modes"], job["constant_strain"],
                     job["axial"], job.get("specialize", False), job.get("body"))
    out = integrate_scenes(model, job["integrator"], job["support"], job["formulation"],
                           job["modes"], job["constant_strain"], job.get("body"), job,
                           job["dt"], job["stride"], int(job["n_out"]), job["record"])
    return dict(out, start=job["start"], stop=job["stop"])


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
    ``job`` (of an auto job, its first scene's proposed model: the others its decisions run
    compile in the tasks, the generic loops once); returns the worker's code (sweepbeam
    version, kernel digest, Numba version) so that a cluster's workers can be checked against
    the parent."""
    pid = job.get("client_pid")
    if pid is not None and pid != os.getpid():
        from threadpoolctl import threadpool_limits

        threadpool_limits(1, user_api="blas")
    if job["formulation"] == auto.AUTO:
        job = auto_warm_job(job)
        if job is None:
            return provenance()
    # The table stays whole: the first scene's row indexes its pieces in it.
    tiny = {k: (v[:1] if isinstance(v, np.ndarray) and k != "table" else v)
            for k, v in job.items()}
    tiny.update(n_out=2, stride=np.ones(1, np.int64), stop=tiny["start"] + 1)
    integrate_job(tiny)
    return provenance()


def auto_warm_job(job):
    """The modal job of an auto job's first scene's proposed model, or None (decided by runs)."""
    scene = job["scenes"][0]
    proposal = auto.propose(scene, job["tolerance"], job["max_dt"], job["output_interval"])
    if proposal is None:
        return None
    choice = proposal.choice
    return dict(job, formulation=choice.formulation, modes=choice.modes, constant_strain=True,
                axial=choice.axial, integrator=choice.integrator, specialize=False,
                body=body_of(scene), dt=np.full(len(job["scenes"]), choice.dt),
                stride=np.full(len(job["scenes"]), auto.stride(choice.dt,
                                                               job["output_interval"])))
