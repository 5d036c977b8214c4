"""One schema: every builder's variables match sweepbeam/_variables.py, simulate and sweep use the
same names, and the files keep the CF 1.8 rules that the IOOS compliance checker enforces
(sweeps/cf_check.py runs the checker itself; these tests need only netCDF4)."""
import json

import netCDF4
import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam._variables import SCENE_OUTCOMES, VARIABLES, variable
from sweepbeam._version import provenance
from sweepbeam.campbell import campbell
from sweepbeam.engine import resolve_config
from sweepbeam.engine._checkpoint import MANIFEST, Checkpoints
from sweepbeam.engine._executor import warm_workers
from sweepbeam.kernels.batch import STATUS_DIVERGED, STATUS_OK
from sweepbeam.netcdf import write_netcdf
from sweepbeam.status import STATUS_NAMES, Status

# A small sweep that has both outcomes: linear diverges above its critical speed (3.8 rad/s at
# L = 10 m) at about 0.6 s at constant spin 12 rad/s; proposed runs to the end.  Histories every
# 10 ms, like simulate's: divergence is looked for at each sample, so steps match it exactly.
SMALL = dict(support="cantilever", formulations=["linear", "proposed"], t_end=1.0,
             output_interval=0.01, grid=dict(omega_s=[2.0, 12.0], T_s=[0.0], L=[10.0]))
# The netCDF types of CF 1.8 (section 2.2): no 64-bit integers, no unsigned types.
CF_18_TYPES = {np.dtype(t) for t in ("S1", "i1", "i2", "i4", "f4", "f8")}
# Variables whose own dims differ from the table's, by builder (``variable(..., dims=)``).
OWN_DIMS = {("campbell", "omega"): ("omega",), ("critical_speeds", "instability"): ("L",)}


@pytest.fixture(scope="module")
def swept():
    return sb.sweep(SMALL, progress=False)


@pytest.fixture(scope="module")
def simulated():
    return sb.simulate(sb.paper_example(1, t_end=0.2), "proposed")


@pytest.fixture(scope="module")
def builders(swept, simulated):
    return {"sweep": swept, "simulate": simulated,
            "simulate_exact": sb.simulate(sb.paper_example(1, t_end=0.2), formulation="exact"),
            "classify": sb.classify(swept, reference="proposed"),
            "campbell": campbell(omega=[0.0, 2.0]),
            "critical_speeds": sb.critical_speeds(lengths=(10.0,),
                                                  formulations=("linear", "proposed"))}


def test_kernel_status_codes_are_the_enum():
    assert (STATUS_OK, STATUS_DIVERGED) == (Status.OK, Status.DIVERGED)
    assert STATUS_NAMES == ("ok", "diverged", "inaccurate", "unstable_step", "unverified")
    assert all(STATUS_NAMES[code] == code.meaning for code in Status)


@pytest.mark.parametrize("builder", ["sweep", "simulate", "simulate_exact", "classify",
                                     "campbell", "critical_speeds"])
def test_every_variable_is_the_tables(builders, builder):
    ds = builders[builder]
    for name, var in ds.variables.items():
        spec = VARIABLES[name]  # a KeyError names a variable built outside the table
        own = OWN_DIMS.get((builder, name), spec.dims)
        assert var.dims[len(var.dims) - len(own):] == own, (name, var.dims)
        for key, value in spec.attrs().items():
            if key == "comment" and name == "status" and builder == "classify":
                continue  # classify says that it set the codes
            np.testing.assert_array_equal(var.attrs[key], value, err_msg=f"{name}.{key}")
        if spec.dtype is not None:
            assert var.dtype == np.dtype(spec.dtype), name
    for key in ("Conventions", "title", "history", "created"):
        assert isinstance(ds.attrs[key], str) and ds.attrs[key], key
    for key, value in provenance().items():
        assert ds.attrs[key] == value, key


def test_simulate_and_sweep_name_the_outcomes_alike(swept, simulated):
    for name in SCENE_OUTCOMES:
        assert name in swept.data_vars and name in simulated.attrs, name
    assert simulated.attrs["status"] in STATUS_NAMES
    # wall_time is the whole call, so it holds the kernel's clock and more.
    assert simulated.attrs["wall_time"] > simulated.attrs["kernel_time"] > 0
    assert "wall_time" not in swept and "time_diverged" not in simulated.attrs


def test_sweep_outcomes_mean_what_simulate_says(swept):
    # The same scenes alone: linear diverges at 12 rad/s, the rest run every step.
    for formulation, omega_s in [("linear", 12.0), ("proposed", 12.0), ("linear", 2.0)]:
        scene = sb.Scene(sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                         sb.ConstantSpin(omega_s), SMALL["t_end"])
        cell = swept.sel(formulation=formulation, omega_s=omega_s, T_s=0.0, L=10.0)
        alone = sb.simulate(scene, formulation=formulation)  # history every 10 ms, as swept
        assert STATUS_NAMES[int(cell.status)] == alone.attrs["status"]
        assert int(cell.steps) == alone.attrs["steps"]
        np.testing.assert_equal(float(cell.t_diverged), alone.attrs["t_diverged"])
    assert (swept.status == Status.DIVERGED).sum() == 1


def test_an_integer_that_does_not_fit_its_type_is_refused():
    with pytest.raises(ValueError, match=r"steps holds values in \[0, 4294967296\].*int32"):
        variable("steps", np.array([0, 2**32]))


def _file_problems(path):
    """The CF 1.8 rules that the compliance checker found broken before (issue 14), on the file
    itself (netCDF4, not xarray: what another program reads)."""
    problems = []
    with netCDF4.Dataset(path) as nc:
        for key in ("Conventions", "title", "history"):
            if not getattr(nc, key, ""):
                problems.append(f"no global {key}")
        if getattr(nc, "Conventions", "CF-1.8") != "CF-1.8":
            problems.append(f"Conventions {nc.Conventions}")
        for name, var in nc.variables.items():
            kind = str if var.dtype is str else np.dtype(var.dtype)
            if kind is not str and kind not in CF_18_TYPES:
                problems.append(f"{name} is {kind}")
            if name in nc.dimensions and "_FillValue" in var.ncattrs():
                problems.append(f"coordinate {name} has _FillValue")
            if "units" not in var.ncattrs() and kind is not str and "flag_values" not in \
                    var.ncattrs():
                problems.append(f"{name} has no units")
            if "flag_values" in var.ncattrs() and var.flag_values.dtype != var.dtype:
                problems.append(f"{name}'s flag_values are not of its type")
        if "time" in nc.variables:
            time = nc.variables["time"]
            if getattr(time, "standard_name", None) != "time":
                problems.append("time has no standard_name time")
            if " since " not in time.units:
                problems.append(f"time units {time.units!r} have no epoch")
    return problems


@pytest.mark.parametrize("builder", ["sweep", "simulate", "classify"])
def test_files_keep_the_cf_rules_and_read_back_identical(builders, builder, tmp_path):
    ds = builders[builder]
    path = write_netcdf(ds, tmp_path / f"{builder}.nc")
    assert _file_problems(path) == []
    with sb.open_dataset(path) as back:
        xr.testing.assert_identical(back.load(), ds)
        assert back.time.dtype == np.float64  # seconds, not dates of the nominal epoch


def test_the_rules_see_what_the_checker_saw(tmp_path):
    """The rule checker is not blind: a file written the old way (xarray's defaults, int64,
    no CF attributes) breaks every rule."""
    ds = xr.Dataset({"steps": ("time", np.arange(3, dtype=np.int64), {"units": "1"})},
                    coords={"time": ("time", np.arange(3.0), {"units": "s"})})
    ds.to_netcdf(tmp_path / "old.nc", engine="netcdf4")
    problems = _file_problems(tmp_path / "old.nc")
    for expected in ("no global Conventions", "no global title", "no global history",
                     "steps is int64", "coordinate time has _FillValue",
                     "time has no standard_name time", "time units 's' have no epoch"):
        assert expected in problems


def test_cf_xarray_reads_the_status_flags(swept):
    import cf_xarray  # noqa: F401 (registers the .cf accessor; a test dependency)
    status = swept.status
    assert bool((status.cf == "diverged").sel(formulation="linear", omega_s=12.0).all())
    assert int((status.cf == "ok").sum()) == 3
    assert status.cf.flags.unstable_step.sum() == 0


# --- provenance -------------------------------------------------------------------------------

def _manifest(tmp_path, **changes):
    config = resolve_config(dict(support="cantilever", t_end=0.5, grid=dict(L=[10.0])))
    checkpoints = Checkpoints(tmp_path / "out.nc", config)
    checkpoints.open()
    path = tmp_path / "out.nc.partial" / MANIFEST
    manifest = json.loads(path.read_text())
    path.write_text(json.dumps({**manifest, **changes}))
    return checkpoints


def test_checkpoints_of_the_same_code_resume(tmp_path):
    _manifest(tmp_path).open()  # no error


@pytest.mark.parametrize("key", ["kernel_sources_sha256", "numba_version", "software"])
def test_checkpoints_of_other_code_are_refused_naming_it(tmp_path, key):
    checkpoints = _manifest(tmp_path, **{key: "other"})
    with pytest.raises(ValueError, match=rf"other code \({key}: other -> .*--restart"):
        checkpoints.open()


def test_old_manifests_without_a_digest_are_refused(tmp_path):
    config = resolve_config(dict(support="cantilever", t_end=0.5, grid=dict(L=[10.0])))
    folder = tmp_path / "out.nc.partial"
    folder.mkdir()
    (folder / MANIFEST).write_text(json.dumps(dict(config=config.canonical(),
                                                   config_hash=config.hash, software="0.1.0")))
    with pytest.raises(ValueError, match="kernel_sources_sha256: unknown -> "):
        Checkpoints(tmp_path / "out.nc", config).open()


class _Workers:
    """A stand-in dask client whose one worker reports ``code``."""

    def __init__(self, code):
        self.code = code

    def scheduler_info(self):
        return {"workers": {"tcp://w1": {}}}

    def run(self, function, job, workers):
        return {"tcp://w1": self.code}


def test_workers_with_other_kernels_are_refused():
    warm_workers(_Workers(provenance()), job=None)  # the same code: accepted
    other = {**provenance(), "kernel_sources_sha256": "0" * 64}
    with pytest.raises(ValueError, match="tcp://w1: kernel_sources_sha256: .* -> 0000"):
        warm_workers(_Workers(other), job=None)
