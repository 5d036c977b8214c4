"""The sweep engine: same values whatever the batching, workers or scheduler; divergence flagged
and contained; failed batches reported; killed sweeps resume to the uninterrupted result."""
import glob
import importlib
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam.engine import SweepFailed

SWEEP_EXECUTOR = importlib.import_module("sweepbeam.engine._executor")

# Small and short: linear diverges above its critical speed (3.8 rad/s at L = 10 m, within
# about a second of a 1 s spin-up to 12 rad/s), the rest run to the end.  T_s = 0 is constant spin.
SMALL = dict(support="cantilever", formulations=["linear", "proposed"], t_end=2.0,
             grid=dict(omega_s=[2.0, 12.0], T_s=[0.0, 1.0], L=[10.0, 12.0, 14.0]))


def comparable(ds):
    """Everything but what a run measures (kernel_time) and when it ran (created, history)."""
    ds = ds.drop_vars("kernel_time")
    ds.attrs.pop("created")
    ds.attrs.pop("history")
    return ds


@pytest.fixture(scope="module")
def reference():
    return sb.sweep(SMALL, progress=False)


def test_dataset_layout_and_metadata(reference):
    ds = reference
    assert ds.status.dims == ("formulation", "omega_s", "T_s", "L")
    assert list(ds.formulation.values) == ["linear", "proposed"]
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert ds.status.dtype == np.int8
    assert list(ds.status.attrs["flag_values"]) == [0, 1, 2, 3, 4]
    assert ds.status.attrs["flag_meanings"] == "ok diverged inaccurate unstable_step unverified"
    for key in ("support", "integrator", "t_end", "modes", "config", "config_hash", "software",
                "created", "rho", "E", "A", "I"):
        assert key in ds.attrs, key
    # The step depends on L (axial frequencies ~ 1/L) and is the same for every T_s.
    assert ds.dt.dims == ("formulation", "omega_s", "L") and np.all(np.diff(ds.dt[0, 0]) > 0)


def test_divergence_is_flagged_and_the_rest_continue(reference):
    # Linear loses stability above its critical speed (3.8 rad/s at L = 10 m) whatever the spin
    # profile; 2 rad/s is below every critical speed of the grid.
    assert np.all(reference.status.sel(formulation="linear", omega_s=12.0) == 1)
    assert np.all(reference.status.sel(omega_s=2.0) == 0)
    diverged, ok = reference.status == 1, reference.status == 0
    assert int(diverged.sum()) + int(ok.sum()) == reference.status.size
    for name in ("u2_min", "u2_max", "steady_mean", "steady_std"):
        assert np.all(np.isnan(reference[name].values[diverged.values]))
        assert np.all(np.isfinite(reference[name].values[ok.values]))
    t_div = reference.t_diverged.values
    assert np.all((t_div[diverged.values] > 0) & (t_div[diverged.values] < SMALL["t_end"]))
    assert np.all(np.isnan(t_div[ok.values]))
    assert np.all(reference.steps.values[ok.values] == np.round(2.0 / reference.dt).broadcast_like(
        reference.steps).values[ok.values])


@pytest.mark.parametrize("formulation, omega_s", [("proposed", 2.0), ("linear", 12.0)])
def test_a_scene_matches_simulate_bit_for_bit(formulation, omega_s):
    ds = sb.sweep(SMALL, output_interval=0.01, progress=False)
    scene = sb.Scene(sb.Beam(L=12.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                     sb.SpinUp(omega_s, 1.0), 2.0)
    alone = sb.simulate(scene, formulation=formulation)
    swept = ds.sel(formulation=formulation, omega_s=omega_s, T_s=1.0, L=12.0)
    np.testing.assert_array_equal(swept.u2_probe.values, alone.u2_probe.values)
    np.testing.assert_array_equal(swept.u1_probe.values, alone.u1_probe.values)
    np.testing.assert_array_equal(swept.time.values, alone.time.values)
    assert float(swept.dt) == alone.attrs["dt"]
    assert int(swept.status) == (alone.attrs["status"] == "diverged")
    if alone.attrs["status"] == "ok":  # the summary sees every step, the history every 10 ms
        assert float(swept.u2_min) <= float(alone.u2_probe.min()) < 0.999 * float(swept.u2_min)
    else:
        assert np.isnan(float(swept.u2_min))


@pytest.mark.parametrize("specialize", [False, True])
def test_condensed_axial_modes_match_simulate(specialize):
    """Also with kernels compiled for the mode counts (the sweep's ``specialize``): the same
    bits as the generic simulate."""
    ds = sb.sweep(SMALL, axial="condensed", formulations=["proposed"], omega_s=[2.0], L=[12.0],
                  output_interval=0.01, progress=False, specialize=specialize)
    scene = sb.Scene(sb.Beam(L=12.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                     sb.SpinUp(2.0, 1.0), 2.0)
    alone = sb.simulate(scene, formulation="proposed", axial="condensed")
    swept = ds.sel(formulation="proposed", omega_s=2.0, T_s=1.0, L=12.0)
    np.testing.assert_array_equal(swept.u2_probe.values, alone.u2_probe.values)
    assert float(swept.dt) == alone.attrs["dt"] and ds.attrs["axial"] == "condensed"
    assert float(swept.omega_axial_max) == 0.0


@pytest.mark.parametrize("options", [dict(batch_size=1, workers=1), dict(batch_size=5, workers=2),
                                     dict(batch_size=7, scheduler="processes", workers=2)],
                         ids=["1x1", "5x2-threads", "7x2-processes"])
def test_results_do_not_depend_on_batches_workers_or_executor(reference, options):
    xr.testing.assert_identical(comparable(sb.sweep(SMALL, progress=False, **options)),
                                comparable(reference))


def test_a_local_cluster_gives_the_same_dataset(reference):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        on_cluster = sb.sweep(SMALL, client=client, batch_size=4, progress=False)
        by_address = sb.sweep(SMALL, address=cluster.scheduler_address, progress=False)
    xr.testing.assert_identical(comparable(on_cluster), comparable(reference))
    xr.testing.assert_identical(comparable(by_address), comparable(reference))


def test_written_file_round_trips_and_is_compressed(reference, tmp_path):
    out = tmp_path / "small.nc"
    written = sb.sweep(SMALL, out=out, progress=False)
    assert not os.path.exists(f"{out}.partial")  # checkpoints go once the file is complete
    with sb.open_dataset(out) as ds:
        xr.testing.assert_identical(comparable(ds.load()), comparable(reference))
        assert ds.u2_min.encoding["zlib"] and ds.status.dtype == np.int8
    # Calling again returns the finished file, computing nothing.
    again = sb.sweep(SMALL, out=out, progress=False)
    assert again.attrs["created"] == written.attrs["created"]


def test_a_failing_batch_is_reported_with_its_scenes(reference, tmp_path, monkeypatch):
    real = SWEEP_EXECUTOR.integrate_job

    def fails_at_14(job):
        if 14.0 in job["L"]:
            raise RuntimeError("injected failure")
        return real(job)

    monkeypatch.setattr(SWEEP_EXECUTOR, "integrate_job", fails_at_14)
    out = tmp_path / "failing.nc"
    with pytest.raises(SweepFailed) as err:
        sb.sweep(SMALL, out=out, batch_size=1, workers=2, progress=False)
    message = str(err.value)
    assert "8 batch(es) failed (8 scenes)" in message and "injected failure" in message
    assert "L=14" in message and "L=10" not in message
    assert len(err.value.failed) == 8 and not out.exists()
    assert len(glob.glob(f"{out}.partial/batch-*.npz")) == 16  # the others are kept
    log = tmp_path / "computed.txt"  # dask may run a copy of the task function: log to a file

    def logged(job):
        with open(log, "a") as f:
            f.writelines(f"{length}\n" for length in job["L"])
        return real(job)

    monkeypatch.setattr(SWEEP_EXECUTOR, "integrate_job", logged)
    resumed = sb.sweep(SMALL, out=out, progress=False)
    assert log.read_text().split() == ["14.0"] * 8  # only the scenes that had failed
    xr.testing.assert_identical(comparable(resumed), comparable(reference))


# --- resume -----------------------------------------------------------------------------------

# 72 scenes that all run to the end (no divergence cuts one short), 1-2 s of integration in
# 1-scene batches on one worker: long enough to kill mid-run.
KILLED = """
support = "cantilever"
formulations = ["proposed"]
t_end = 10.0
[grid]
omega_s = {start = 0.5, stop = 2.0, num = 8}
T_s = [2.0, 3.0, 4.0]
L = [10.0, 11.0, 12.0]
"""


def run_cli(config, out, *extra):
    return subprocess.run([sys.executable, "-m", "sweepbeam.cli", "sweep", str(config), "--out",
                           str(out), "--quiet", *extra], capture_output=True, text=True)


def test_a_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    config = tmp_path / "killed.toml"
    config.write_text(KILLED)
    out = tmp_path / "killed.nc"
    parts = f"{out}.partial/batch-*.npz"
    # A new session, so that the kill reaches the sweep's whole process group and nothing else.
    proc = subprocess.Popen([sys.executable, "-m", "sweepbeam.cli", "sweep", str(config),
                             "--out", str(out), "--quiet", "--workers", "1", "--batch-size", "1"],
                            start_new_session=True, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while len(glob.glob(parts)) < 5 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(glob.glob(parts))
    assert proc.returncode == -signal.SIGKILL and not out.exists()
    assert 5 <= done < 72, f"{done} of 72 batches checkpointed before the kill"
    resumed = run_cli(config, out, "--batch-size", "4")  # another batch size: still resumable
    assert resumed.returncode == 0, resumed.stderr
    uninterrupted = sb.sweep(str(config), progress=False)
    with sb.open_dataset(out) as ds:
        xr.testing.assert_identical(comparable(ds.load()), comparable(uninterrupted))


def test_a_changed_config_is_refused_until_restart(tmp_path):
    config = tmp_path / "a.toml"
    config.write_text('support = "cantilever"\nformulations = ["proposed"]\nt_end = 0.5\n'
                      '[grid]\nL = [10.0, 12.0]\n')
    out = tmp_path / "a.nc"
    os.makedirs(f"{out}.partial")
    # Checkpoints of an earlier, different sweep (t_end 1.0): refused, naming the change.
    sb.sweep(str(config), out=out, t_end=1.0, progress=False)  # completes: file is t_end 1.0
    changed = run_cli(config, out)
    assert changed.returncode == 2 and "Traceback" not in changed.stderr
    assert "t_end: 1.0 -> 0.5" in changed.stderr and "--restart" in changed.stderr
    from sweepbeam.engine._checkpoint import Checkpoints
    from sweepbeam.engine import resolve_config

    Checkpoints(tmp_path / "b.nc", resolve_config(str(config), t_end=1.0)).open()
    refused = run_cli(config, tmp_path / "b.nc")
    assert refused.returncode == 2 and "different config" in refused.stderr
    assert "t_end: 1.0 -> 0.5" in refused.stderr
    assert run_cli(config, out, "--restart").returncode == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["t_end"] == 0.5
