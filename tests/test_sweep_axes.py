"""Any scalar of a scene is a grid axis (issue 15): dims named after the axes with units, a
scene of the sweep equals simulate of its Scene bit for bit, resume is bit-identical over new
axes, and today's configs keep their hash and layout."""
import glob
import importlib
import json

import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam.engine import SweepFailed, parse_config, resolve_config
from sweepbeam.engine._plan import ScenePlan
from test_sweep import comparable

SWEEP_EXECUTOR = importlib.import_module("sweepbeam.engine._executor")
SWEEP_RUN = importlib.import_module("sweepbeam.engine._run")

MATERIAL = sb.scenes.PAPER_MATERIAL
# Paper scenes over new axes (material, a zero hub radius): the kernels run them today.  Short:
# the proposed method's generic RK4 loop, compiled for the rest of the suite too.
PAPER_AXES = dict(support="cantilever", formulations=["proposed", "hdv"], t_end=0.5,
                  output_interval=0.01,
                  grid=dict(rho=[1.2, 2.0], omega_s=[3.0, 5.0], hub_radius=[0.0], T_s=[1.0],
                            E=[7.0e10, 9.0e10]))


@pytest.fixture(scope="module")
def paper_axes():
    return sb.sweep(PAPER_AXES, progress=False, workers=1)


def test_dims_are_named_after_the_axes_with_units(paper_axes):
    ds = paper_axes
    # formulation, the classic axes, then the others in the config's order
    assert ds.status.dims == ("formulation", "omega_s", "T_s", "L", "rho", "hub_radius", "E")
    assert ds.L.values.tolist() == [10.0]  # not given: the paper's, a one-value dim as ever
    for axis, unit in (("rho", "kg/m"), ("hub_radius", "m"), ("E", "Pa"), ("omega_s", "rad/s")):
        assert ds[axis].attrs["units"] == unit and ds[axis].attrs["long_name"], axis
    for name, var in ds.variables.items():
        if name != "formulation":
            assert "units" in var.attrs and "long_name" in var.attrs, name
    # The step depends on the material and omega_s, not on T_s; the fixed material is in attrs.
    assert ds.dt.dims == ("formulation", "omega_s", "L", "rho", "hub_radius", "E")
    assert "rho" not in ds.attrs and "E" not in ds.attrs
    assert ds.attrs["A"] == MATERIAL["A"] and ds.attrs["I"] == MATERIAL["I"]
    assert json.loads(ds.attrs["config"])["dims"] == list(ds.status.dims)


@pytest.mark.parametrize("formulation", ["proposed", "hdv"])
def test_every_scene_equals_simulate_of_its_scene(paper_axes, formulation):
    """Scenes are numbered in C order over the dims: each point of the dataset holds the
    history of the Scene made by hand from its coordinates, to the last bit."""
    for rho in (1.2, 2.0):
        for E in (7.0e10, 9.0e10):
            for omega in (3.0, 5.0):
                beam = sb.Beam(rho=rho, E=E, A=MATERIAL["A"], I=MATERIAL["I"], L=10.0)
                alone = sb.simulate(sb.Scene(beam, "cantilever", sb.SpinUp(omega, 1.0), 0.5),
                                    formulation=formulation)
                swept = paper_axes.sel(formulation=formulation, rho=rho, E=E, omega_s=omega)
                np.testing.assert_array_equal(swept.u2_probe.values.reshape(-1),
                                              alone.u2_probe.values)
                assert float(swept.dt.squeeze()) == alone.attrs["dt"]


def test_resume_over_new_axes_is_bit_identical(paper_axes, tmp_path, monkeypatch):
    real = SWEEP_EXECUTOR.integrate_job

    def fails_on_heavy_beams(job):
        # rho = 2 kg/m: EA / (rho L^2) = 1.4e5 and 1.8e5; rho = 1.2: 2.3e5 and 3.0e5 (rad/s)^2
        if np.any(job["c_axial"] < 2.0e5):
            raise RuntimeError("injected failure")
        return real(job)

    out = tmp_path / "axes.nc"
    monkeypatch.setattr(SWEEP_EXECUTOR, "integrate_job", fails_on_heavy_beams)
    with pytest.raises(SweepFailed) as err:
        sb.sweep(PAPER_AXES, out=out, batch_size=1, workers=1, progress=False)
    assert "rho=2" in str(err.value) and "rho=1.2" not in str(err.value)
    assert len(glob.glob(f"{out}.partial/batch-*.npz")) == 8  # the rho = 1.2 half
    monkeypatch.setattr(SWEEP_EXECUTOR, "integrate_job", real)
    # A grid that differs in a new axis, or in the order of the dims, is refused by name.
    changed = dict(PAPER_AXES, grid=dict(PAPER_AXES["grid"], E=[7.0e10, 8.0e10]))
    with pytest.raises(ValueError, match=r"grid\.E: \[70000000000\.0, 90000000000\.0\] -> "):
        sb.sweep(changed, out=out, progress=False)
    reordered = dict(PAPER_AXES, dims=["formulation", "omega_s", "T_s", "L", "E", "rho",
                                       "hub_radius"])
    with pytest.raises(ValueError, match=r"different config \(changed: dims"):
        sb.sweep(reordered, out=out, progress=False)
    resumed = sb.sweep(PAPER_AXES, out=out, batch_size=3, workers=1, progress=False)
    xr.testing.assert_identical(comparable(resumed), comparable(paper_axes))


# The config of tests/test_sweep.py and its hash as the code before issue 15 wrote it: a
# changed canonical form would orphan every checkpoint and file of an existing sweep.
SMALL = dict(support="cantilever", formulations=["linear", "proposed"], t_end=2.0,
             grid=dict(omega_s=[2.0, 12.0], T_s=[0.0, 1.0], L=[10.0, 12.0, 14.0]))
SMALL_HASH = "21bba365baccd72365c559d3ace10266f4c27b8596a21685c10ba3914c295d3a"


def test_todays_configs_keep_their_hash_and_layout():
    cfg = parse_config(SMALL)
    assert cfg.hash == SMALL_HASH and cfg.is_classic
    assert cfg.dims == ("formulation", "omega_s", "T_s", "L")
    # The axes in another order, or given in [scene] defaults: the same scenes, the same dims.
    swapped = dict(SMALL, grid=dict(L=SMALL["grid"]["L"], T_s=[0.0, 1.0], omega_s=[2.0, 12.0]),
                   scene=dict(hub_radius=0.0, bending="chordwise", spin="spin_up"))
    assert parse_config(swapped).hash == SMALL_HASH
    assert parse_config(swapped).dims == cfg.dims
    plan = ScenePlan(cfg)
    assert plan.step_dims == ("formulation", "omega_s", "L")
    assert ScenePlan(parse_config({**SMALL, "material": MATERIAL})).dims == cfg.dims


def test_the_canonical_form_keeps_the_order_of_new_axes():
    cfg = parse_config(PAPER_AXES)
    again = parse_config(json.loads(cfg.to_json()))  # JSON sorts the grid's keys
    assert again.dims == cfg.dims and again.hash == cfg.hash
    other = parse_config(dict(PAPER_AXES, grid=dict(E=[7.0e10, 9.0e10], hub_radius=[0.0],
                                                     omega_s=[3.0, 5.0], rho=[1.2, 2.0],
                                                     T_s=[1.0])))
    assert other.dims[-3:] == ("E", "hub_radius", "rho") and other.hash != cfg.hash


def test_classify_and_plot_read_other_dims_and_boundaries_refuse_them(paper_axes, tmp_path,
                                                                      capsys):
    classified = sb.classify(paper_axes, reference="proposed")
    assert classified.status.dims == paper_axes.status.dims
    # The linearization follows each scene's material: the top axial frequency (dynamic axial
    # modes) scales as sqrt(E / rho), and the spin of 3-5 rad/s moves it by (Omega / omega)^2
    # ~ 1e-6 of itself (omega ~ 2300 rad/s).
    w = classified.omega_max.sel(formulation="proposed", omega_s=3.0, L=10.0, hub_radius=0.0)
    ratio = w.sel(rho=2.0, E=9.0e10) / w.sel(rho=1.2, E=7.0e10)
    assert float(ratio) == pytest.approx((9.0 / 7.0 * 1.2 / 2.0) ** 0.5, rel=1e-5)
    path = tmp_path / "axes.nc"
    sb.netcdf.write_netcdf(classified, str(path))
    from sweepbeam.cli import main
    with pytest.raises(SystemExit) as exited:
        main(["plot", str(path), "--no-classify"])
    assert exited.value.code == 2
    # hub_radius has one value: nothing to choose there
    assert "also over rho, E: choose one value of each" in capsys.readouterr().err
    assert main(["plot", str(path), "--no-classify", "--select", "rho=2", "--select", "E=9e10",
                 "-o", str(tmp_path / "m")]) == 0
    assert (tmp_path / "m-omega_s.png").exists()  # one T_s, one L: the peak over omega_s
    with pytest.raises(ValueError, match="trace_boundaries takes grids over omega_s, T_s and L"):
        sb.trace_boundaries(PAPER_AXES, along="omega_s")


CANTILEVER = dict(support="cantilever", formulations=["proposed"], t_end=0.5,
                  output_interval=0.01)
# New physics over its own axes (issue 15): each a sweep whose scenes must equal simulate's.
NEW_PHYSICS = {
    "tip_mass": dict(CANTILEVER, grid=dict(omega_s=[3.0], tip_mass=[0.0, 0.6],
                                           tip_inertia=[0.0, 0.2])),
    "hub_radius": dict(CANTILEVER, grid=dict(hub_radius=[0.0, 1.0], T_s=[1.0])),
    "damping": dict(CANTILEVER, grid=dict(damping_ratio=[0.0, 0.05], omega_s=[3.0])),
    "slew": dict(CANTILEVER, scene=dict(spin="slew"), grid=dict(T_s=[0.2], T_coast=[0.0, 0.1])),
    "ripple": dict(CANTILEVER, scene=dict(spin="ripple", ripple_frequency=20.0),
                   grid=dict(T_s=[0.0], ripple_amplitude=[0.0, 0.1])),
    "flapwise": dict(CANTILEVER, scene=dict(bending="flapwise"),
                     grid=dict(base_az=[0.0, -9.81], T_s=[1.0])),
    "base": dict(CANTILEVER, grid=dict(base_ax=[0.0, 2.0], base_frequency=[0.0, 5.0])),
    "constant": dict(CANTILEVER, scene=dict(spin="constant"), grid=dict(omega_s=[0.0, 2.0])),
}


@pytest.mark.parametrize("name", list(NEW_PHYSICS))
def test_new_physics_axes_sweep_like_simulate(name):
    config = NEW_PHYSICS[name]
    ds = sb.sweep(config, progress=False, workers=1)
    cfg = resolve_config(config)
    assert ds.status.dims == cfg.dims
    plan = ScenePlan(cfg)
    for flat in range(plan.n_scenes):
        index = np.unravel_index(flat, plan.shape)
        alone = sb.simulate(plan.scene(flat), formulation=cfg.formulations[index[0]])
        swept = ds.u2_probe.values[index]
        np.testing.assert_array_equal(swept, alone.u2_probe.values)


def test_a_tabulated_spin_from_csv_is_one_scene_setting(tmp_path):
    table = tmp_path / "omega.csv"
    times = np.linspace(0.0, 0.4, 9)
    table.write_text("t,omega\n" + "".join(f"{t},{5 * t}\n" for t in times))
    config = dict(CANTILEVER, scene=dict(spin="tabulated", spin_table=str(table)),
                  grid=dict(L=[8.0, 10.0]))
    cfg = resolve_config(config)
    assert cfg.dims == ("formulation", "L")  # the table is the whole spin history
    again = parse_config(json.loads(cfg.to_json()))  # the table's values, not its path, count
    assert again.hash == cfg.hash and again.spin_table == cfg.spin_table
    ds = sb.sweep(config, progress=False, workers=1)
    scene = sb.Scene(sb.Beam(L=8.0, **MATERIAL), "cantilever",
                     sb.TabulatedSpin.from_csv(str(table)), 0.5)
    np.testing.assert_array_equal(ds.u2_probe.sel(formulation="proposed", L=8.0).values,
                                  sb.simulate(scene, formulation="proposed").u2_probe.values)
