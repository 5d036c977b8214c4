"""Every sweep the engine writes can be classified and mapped: auto rows and mixed ones, fixed
values in [scene], other dims; the reference is the exact beam over the result's own scenes, kept
next to the result and reused.

The grids are tiny (t_end 2 s, a handful of scenes) so that the exact beam's reference takes
seconds; the physics checks are independent of the code under test: the highest frequency of a
linearized model at low spin against the textbook cantilever frequencies, auto's rows against the
exact beam at classify's tolerance.
"""
import math
import re
import warnings

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import auto
from sweepbeam.classify import (
    DEFAULT_PEAK_TOLERANCE,
    INACCURATE,
    OK,
    SweepScenes,
    cached_reference,
    linearized_dynamics,
    parse_model,
    reference_config,
    reference_sweep,
)
from sweepbeam.cli import main
from sweepbeam.engine import resolve_config
from sweepbeam.maps import judged_by, map_view, plot_maps
from sweepbeam.netcdf import write_netcdf
from sweepbeam.scenes import PAPER_MATERIAL

# Modal scenes and (at 2 rad/s on the 8 m beam in 2 s) one fast enough that auto may run the
# exact beam there; every scene has its own decision key (no scene follows another's).  t_end is
# an odd number of 10 ms intervals: simulate's step ladder tops at the largest 2^k x 10 ms that
# divides t_end, a sweep's at its output interval (10 ms here), so 2.01 s makes the two ladders
# one and the same scene is decided alike (at t_end = 2 s simulate may take 20 ms steps).
T_END = 2.01
MIXED = dict(support="cantilever", formulations=["auto", "proposed"], t_end=T_END,
             output_interval=0.01, grid=dict(omega_s=[1.0, 2.0], T_s=[2.0], L=[6.0, 8.0]))
# beta_i L of the clamped-free beam (1 + cos b cosh b = 0), textbook values.
CANTILEVER_BETA = (1.875104, 4.694091, 7.854757, 10.995541)


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed") / "mixed.nc"
    return sb.sweep(MIXED, out=out, progress=False), out


@pytest.fixture(scope="module")
def classified(mixed):
    return sb.classify(mixed[0], scheduler="threads", workers=2)


def _scene(omega_s, length):
    return sb.Scene(sb.Beam(L=length, **PAPER_MATERIAL), "cantilever", sb.SpinUp(omega_s, 2.0),
                    T_END)


def test_an_auto_sweep_stores_what_simulate_decides(mixed):
    ds, _ = mixed
    for name in ("model", "error_estimate", "within_tolerance"):
        assert ds[name].dims == ("formulation", "omega_s", "T_s", "L"), name
        assert "long_name" in ds[name].attrs
    assert ds.error_estimate.attrs["units"] == ds.within_tolerance.attrs["units"] == "1"
    flags = ds.within_tolerance.attrs
    assert flags["flag_meanings"] == "no yes not_auto"
    np.testing.assert_array_equal(flags["flag_values"], [0, 1, 2])
    for w in MIXED["grid"]["omega_s"]:
        for length in MIXED["grid"]["L"]:
            at = dict(omega_s=w, T_s=2.0, L=length)
            auto.clear_decisions()  # a fresh decision, as the sweep's own cache makes
            alone = sb.simulate(_scene(w, length), formulation="auto")
            row = ds.sel(formulation="auto", **at)
            assert row.model.item() == alone.attrs["model"]
            # Same scene, same decision: the same bits, not merely close.
            assert float(row.error_estimate) == alone.attrs["error_estimate"]
            assert int(row.within_tolerance) == alone.attrs["within_tolerance"]
            fixed = ds.sel(formulation="proposed", **at)
            assert np.isnan(float(fixed.error_estimate))
            assert int(fixed.within_tolerance) == 2  # not_auto: auto did not choose it
            # a smooth spin-up: the proposed method's default condenses (sweepbeam.condensation)
            assert fixed.model.item().startswith("proposed modes=2,3,2,3 axial=condensed rk4")


def _rest_frequency(model, length):
    """The highest frequency at rest of a cantilever model, from the textbook: the top bending
    mode (beta L)^2 sqrt(EI / rho L^4) with condensed axial modes, else the top axial one
    (2 i - 1) pi / 2L sqrt(EA / rho)."""
    m = PAPER_MATERIAL
    if model.axial == "condensed":
        return CANTILEVER_BETA[model.modes[1] - 1] ** 2 * math.sqrt(m["E"] * m["I"] / m["rho"]) / length**2
    return (2 * model.modes[0] - 1) * math.pi / (2 * length) * math.sqrt(m["E"] * m["A"] / m["rho"])


def test_each_scene_is_linearized_on_the_model_it_ran(mixed):
    ds, _ = mixed
    dynamics = linearized_dynamics(ds)
    assert dynamics.omega_max.dims == ("formulation", "omega_s", "T_s", "L")  # dt's dims
    for f in ("auto", "proposed"):
        for w in MIXED["grid"]["omega_s"]:
            for length in MIXED["grid"]["L"]:
                at = dict(formulation=f, omega_s=w, T_s=2.0, L=length)
                model = parse_model(ds.model.sel(**at).item())
                omega_max = float(dynamics.omega_max.sel(**at))
                # the exact beam (implicit) and the elastica (exponential): no RK4 step limit,
                # nothing to judge
                if model.formulation in ("exact", "elastica"):
                    assert np.isnan(omega_max)
                    continue
                # At Omega <= 2 rad/s the spin stiffens modes of >= 37 rad/s by less than
                # kappa Omega^2 / 2 omega^2 < 1.5 % (kappa < 10 for the first modes); the axial
                # ones not at all to this order.
                rest = _rest_frequency(model, length)
                assert rest * (1 - 1e-6) < omega_max < 1.02 * rest, (at, model)


def test_an_auto_sweep_is_classified_against_the_exact_beam(mixed, classified):
    ds, _ = mixed
    a = classified.attrs
    assert a["reference"] == "exact" and a["reference_source"] == "swept by classify"
    assert a["peak_tolerance"] == DEFAULT_PEAK_TOLERANCE and a["tolerance"] == 0.01
    assert "classification_tolerance" not in a
    # auto aims at 1 % of the history and its estimate is optimistic by at most 3x (issue 12):
    # against the truth every auto scene is well within classify's 5 %.
    auto_row = classified.sel(formulation="auto")
    assert (auto_row.status == OK).all(), auto_row.error.values
    assert float(auto_row.error.max()) < 3 * ds.attrs["tolerance"]
    # The step limit is judged only where RK4 ran: the exact beam's and the elastica's scenes
    # have no omega_max.
    names = ds.model.values.astype(str)
    exact = np.char.startswith(names, "exact ") | np.char.startswith(names, "elastica ")
    assert np.isnan(classified.dt_omega_max.values[exact]).all()
    assert np.isfinite(classified.dt_omega_max.values[~exact]).all()
    text = judged_by(classified)
    assert "the exact beam" in text and "5 % of its peak" in text and "tolerance 0.01" in text


def test_the_peak_tolerance_is_named_apart_and_the_old_name_still_works(mixed):
    ds, _ = mixed
    with pytest.warns(FutureWarning, match="peak_tolerance"):
        old = sb.classify(ds, reference="proposed", tolerance=1e-9)
    assert old.attrs["peak_tolerance"] == 1e-9
    # Against the proposed row at 1e-9 of the peak every auto scene departs: inaccurate.
    assert (old.status.sel(formulation="auto") == INACCURATE).all()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = sb.classify(ds, reference="proposed", peak_tolerance=1e-9)
    assert (new.status == old.status).all()
    assert (new.status.sel(formulation="proposed") == OK).all()  # its own reference


def test_plot_keeps_the_reference_and_reuses_it(mixed, tmp_path, capsys, monkeypatch):
    _, out = mixed
    prefix = str(tmp_path / "m")
    assert main(["plot", str(out), "-o", prefix, "--save", str(tmp_path / "c.nc"),
                 "--workers", "1"]) == 0
    kept = out.with_name("mixed.reference-exact.nc")
    printed = capsys.readouterr().out
    assert f"computed -> {kept}" in printed and kept.exists()
    assert (tmp_path / "m-Ts2.png").stat().st_size > 10_000
    saved = sb.open_dataset(tmp_path / "c.nc")
    assert saved.attrs["reference_source"] == f"the sweep in {kept}"
    # Again: the kept reference, no exact beam run.
    monkeypatch.setattr(sb.engine, "sweep", lambda *a, **k: pytest.fail("swept again"))
    assert main(["plot", str(out), "-o", prefix]) == 0
    assert f"reused {kept} (the same scenes" in capsys.readouterr().out


def test_a_kept_reference_of_other_scenes_is_recomputed_and_said(mixed, tmp_path):
    ds, _ = mixed
    part = ds.isel(omega_s=[0])  # a selection is the sweep of what it selected
    path = str(tmp_path / "ref.nc")
    _, said = cached_reference(part, path, scheduler="threads", workers=1)
    assert said == f"computed -> {path}"
    again, said = cached_reference(ds.isel(omega_s=[1]), path, scheduler="threads", workers=1)
    assert said.startswith(f"recomputed: {path} held another sweep (changed: grid.omega_s: "
                           f"[1.0] -> [2.0]")
    assert again.omega_s.values.tolist() == [2.0]
    _, said = cached_reference(ds.isel(omega_s=[1]), path, recompute=True, scheduler="threads",
                               workers=1)
    assert said.startswith("recomputed (asked)")


# --- any sweep: fixed values in [scene], other dims, other spins ------------------------------

TIP = dict(support="cantilever", formulations=["proposed"], t_end=2.0, output_interval=0.05,
           grid=dict(omega_s=[1.0, 2.0], T_s=[1.0, 2.0], tip_mass=[0.0, 0.5]),
           scene=dict(L=8.0))


@pytest.fixture(scope="module")
def tip(tmp_path_factory):
    out = tmp_path_factory.mktemp("tip") / "tip.nc"
    return sb.sweep(TIP, out=out, progress=False), out


def test_a_tip_mass_grid_with_a_fixed_length_is_classified_and_mapped(tip, tmp_path, capsys):
    ds, out = tip
    assert "L" not in ds.dims
    config = reference_config(ds)
    assert config["formulations"] == ["exact"] and config["scene"] == {"L": 8.0}
    assert config["grid"]["tip_mass"] == [0.0, 0.5]
    # Without a slice the maps cannot be drawn: refused before the reference runs, naming the dim.
    with pytest.raises(SystemExit):
        main(["plot", str(out), "-o", str(tmp_path / "t")])
    err = capsys.readouterr().err
    assert "also over tip_mass" in err and "--select tip_mass=0" in err
    assert not out.with_name("tip.reference-exact.nc").exists()
    assert main(["plot", str(out), "-o", str(tmp_path / "t"), "--select", "tip_mass=0.5",
                 "--save", str(tmp_path / "t.nc")]) == 0
    assert (tmp_path / "t-L8.png").stat().st_size > 10_000
    classified = sb.open_dataset(tmp_path / "t.nc")
    assert classified.attrs["reference"] == "exact"
    # A tip mass lowers every frequency (Rayleigh: more mass, same stiffness): the
    # linearization carries the body.
    w = classified.omega_max.sel(formulation="proposed", omega_s=1.0).isel(T_s=0)
    assert w.dims == ("tip_mass",) and float(w.sel(tip_mass=0.5)) < float(w.sel(tip_mass=0.0))
    view, _, selected = map_view(classified, {"tip_mass": 0.5})
    assert view.status.dims == ("formulation", "omega_s", "T_s", "L") and selected == {"tip_mass": 0.5}


def test_a_selection_is_classified_against_its_own_scenes(tip):
    ds, _ = tip
    part = ds.sel(tip_mass=0.5)
    config = reference_config(part)
    assert config["scene"] == {"L": 8.0, "tip_mass": 0.5} and "tip_mass" not in config["grid"]
    out = sb.classify(part, reference=ds.sel(tip_mass=0.5).assign_coords(
        formulation=["exact"]))  # a stand-in row over the same scenes
    assert out.attrs["reference"] == "exact"
    assert (out.status == OK).all()
    # A selection at the paper's value (no tip mass) is the sweep of the bare beam: its
    # reference's config drops the value, as the canonical form does, and still matches.
    bare = ds.sel(tip_mass=0.0)
    assert reference_config(bare)["scene"] == {"L": 8.0}
    proposed = sb.classify(bare, reference=reference_sweep(bare, formulation="proposed"))
    assert proposed.attrs["reference"] == "proposed, modes 4 6 4 6"


SCENE_KINDS = {
    "slew": dict(scene=dict(spin="slew", T_coast=0.5), grid=dict(omega_s=[1.0, 2.0], T_s=[0.5])),
    "ripple": dict(scene=dict(spin="ripple", ripple_frequency=3.0),
                   grid=dict(omega_s=[1.0], T_s=[0.5], ripple_amplitude=[0.0, 0.1])),
    "hub, damping, flapwise": dict(scene=dict(bending="flapwise", damping_ratio=0.02),
                                   grid=dict(omega_s=[1.0], hub_radius=[0.0, 1.0])),
    "constant spin, base": dict(scene=dict(spin="constant", base_ax=0.5, base_frequency=2.0),
                                grid=dict(omega_s=[1.0, 2.0], L=[6.0])),
}


@pytest.mark.parametrize("kind", SCENE_KINDS, ids=list(SCENE_KINDS))
def test_the_reference_sweeps_the_results_own_scenes(kind):
    config = dict(support="cantilever", formulations=["proposed"], t_end=1.0, **SCENE_KINDS[kind])
    ds = sb.sweep(config, progress=False, scheduler="threads", workers=1)
    reference = resolve_config(reference_config(ds))
    mine = SweepScenes(ds)
    assert reference.dims[1:] == tuple(mine.axes) and reference.formulations == ("exact",)
    grid = reference.grid()
    for index in np.ndindex(grid.shape):
        assert grid.scene(index) == mine.grid.scene(index), index


def test_a_constant_spin_is_mapped_at_t_s_zero_and_a_table_is_refused(tmp_path):
    config = dict(support="cantilever", formulations=["proposed"], t_end=1.0,
                  scene=dict(spin="constant"), grid=dict(omega_s=[1.0, 2.0], L=[6.0, 8.0]))
    ds = sb.sweep(config, progress=False, scheduler="threads", workers=1)
    view, _, _ = map_view(ds)
    assert view.T_s.values.tolist() == [0.0]
    assert [p.split("/")[-1] for p in plot_maps(ds, str(tmp_path / "c"))] == ["c-Ts0.png"]
    table = tmp_path / "spin.csv"
    table.write_text("0,0\n0.3,0.5\n0.6,1\n1,1\n")
    tabulated = sb.sweep(dict(config, scene=dict(spin="tabulated", spin_table=str(table)),
                              grid=dict(L=[6.0, 8.0])), progress=False, scheduler="threads",
                         workers=1)
    with pytest.raises(ValueError, match=r"spin = 'tabulated' has no omega_s"):
        plot_maps(tabulated, str(tmp_path / "t"))
    # classify reads it all the same (against its own row here)
    assert (sb.classify(tabulated, reference="proposed").status == OK).all()


# --- bad input: refused at the edge, by name ------------------------------------------------

@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A sweep file, a simulate file, a sweep of another grid and one of other scenes."""
    folder = tmp_path_factory.mktemp("bad")
    base = dict(support="cantilever", formulations=["proposed"], t_end=0.5,
                grid=dict(omega_s=[1.0, 2.0], T_s=[0.5], L=[8.0]))
    ds = sb.sweep(base, out=folder / "s.nc", progress=False, scheduler="threads", workers=1)
    other_grid = sb.sweep(dict(base, grid=dict(base["grid"], L=[9.0])), progress=False,
                          scheduler="threads", workers=1)
    other_scenes = sb.sweep(dict(base, scene=dict(hub_radius=0.5)), progress=False,
                            scheduler="threads", workers=1)
    simulated = sb.simulate(_scene(1.0, 8.0), "proposed", axial="condensed")
    write_netcdf(simulated, folder / "sim.nc")
    (folder / "junk.nc").write_bytes(b"not netCDF")
    (folder / "dir").mkdir()
    bare = ds.copy()
    bare.attrs = {}
    return dict(ds=ds, bare=bare, other_grid=other_grid, other_scenes=other_scenes, simulated=simulated,
                folder=folder)


# (id, call, exception, pattern): the message names the parameter and what it accepts.
CLASSIFY_CASES = [
    ("result a number", "classify(123)", TypeError,
     r"^result must be an xarray\.Dataset made by sweepbeam\.sweep or the path"),
    ("result missing", "classify(str(folder / 'none.nc'))", ValueError,
     r"^result .*none\.nc does not exist"),
    ("result not netCDF", "classify(folder / 'junk.nc')", ValueError,
     r"^result .*junk\.nc cannot be read as netCDF"),
    ("result a folder", "classify(folder / 'dir')", ValueError, r"^result .*dir is a folder"),
    ("result a simulate Dataset", "classify(simulated)", ValueError,
     r"^result is a simulate Dataset \(one scene's history over time, formulation 'proposed'\)"),
    ("result without its config", "classify(bare)", ValueError,
     r"^result has no 'config' attr"),
    ("peak_tolerance a string", "classify(ds, 'proposed', peak_tolerance='5%')", TypeError,
     r"^peak_tolerance must be a number \(the largest accepted departure"),
    ("peak_tolerance negative", "classify(ds, 'proposed', peak_tolerance=-0.1)", ValueError,
     r"^peak_tolerance must be a finite number > 0"),
    ("tolerance a string", "classify(ds, 'proposed', tolerance='5%')", TypeError,
     r"^tolerance must be a number"),
    ("both tolerances", "classify(ds, 'proposed', tolerance=0.1, peak_tolerance=0.1)", TypeError,
     r"^give peak_tolerance or its deprecated alias tolerance, not both"),
    ("rk4_limit a string", "classify(ds, 'proposed', rk4_limit='x')", TypeError,
     r"^rk4_limit must be a number"),
    ("dynamics a list", "classify(ds, 'proposed', dynamics=[1])", TypeError,
     r"^dynamics must be None or the Dataset of linearized_dynamics"),
    ("reference a number", "classify(ds, reference=3)", TypeError,
     r"^reference must be None \(the exact beam, swept now\), the name of a formulation"),
    ("reference not in the sweep", "classify(ds, reference='naive')", ValueError,
     r"^reference formulation 'naive' is not in the sweep \(proposed\)"),
    ("reference a simulate Dataset", "classify(ds, reference=simulated)", ValueError,
     r"^reference is a simulate Dataset"),
    ("reference a simulate file", "classify(ds, reference=folder / 'sim.nc')", ValueError,
     r"^reference .*sim\.nc\) is a simulate Dataset"),
    ("reference of another grid", "classify(ds, reference=other_grid)", ValueError,
     r"^reference's L values \(9\) differ from the result's \(8\)"),
    ("reference of other scenes", "classify(ds, reference=other_scenes)", ValueError,
     (r"^reference's scenes differ from the result's \(reference -> result: "
      r"scene\.hub_radius: 0\.5 -> None\)")),
    ("sweep options with a reference", "classify(ds, reference='proposed', workers=2)",
     ValueError, r"^workers set the reference sweep that classify runs with reference=None"),
    ("maps select a list", "plot_maps(ds, str(folder / 'm'), select=['L'])", TypeError,
     r"^select must be a mapping of dim -> value"),
    ("maps select off the grid", "plot_maps(ds, str(folder / 'm'), select={'L': 7.0})",
     ValueError, r"^select L = 7\.0 is not on the sweep's grid \(L: 8 m\)"),
    ("maps select not a dim", "plot_maps(ds, str(folder / 'm'), select={'tip_mass': 1.0})",
     ValueError, r"^select names 'tip_mass', not a dim of the sweep \(its dims: omega_s, T_s, L\)"),
    ("maps lengths off the grid", "plot_maps(ds, str(folder / 'm'), lengths=[3.0])", ValueError,
     r"^lengths = 3 is not on the sweep's L grid \(8 m\)"),
    ("boundary deflection unused", ("sb.trace_boundaries(dict(support='cantilever', "
                                    "formulations=['linear'], t_end=1.0, "
                                    "grid=dict(omega_s=[1.0, 2.0])), deflection=1.0)"),
     ValueError, r"^deflection sets what counts as buckled"),
]


@pytest.mark.parametrize("name,call,error,pattern", CLASSIFY_CASES,
                         ids=[c[0] for c in CLASSIFY_CASES])
def test_classify_and_maps_refuse_bad_input_by_name(small, name, call, error, pattern):
    namespace = dict(small, classify=sb.classify, plot_maps=plot_maps, sb=sb)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        with pytest.raises(error, match=pattern):
            eval(call, namespace)


# The command line: refused before any reference sweep or trace runs (sweepbeam.engine.sweep and
# trace_boundaries fail the test if called).
CLI_CASES = [
    ("plot --reference a simulate file", ["plot", "{folder}/s.nc", "--reference",
                                          "{folder}/sim.nc"],
     r"--reference \(.*sim\.nc\) is a simulate Dataset"),
    ("plot a simulate file", ["plot", "{folder}/sim.nc"], r"RESULT .*is a simulate Dataset"),
    ("plot --out a folder", ["plot", "{folder}/s.nc", "--out", "{folder}/dir"],
     r"--out = .*dir' is a folder; --out is the path prefix"),
    ("plot --save a folder", ["plot", "{folder}/s.nc", "--save", "{folder}/dir"],
     r"--save = .*dir' is a folder"),
    ("plot --reference-file a folder", ["plot", "{folder}/s.nc", "--reference-file",
                                        "{folder}/dir"], r"--reference-file = .*dir' is a folder"),
    ("plot --reference-file the result", ["plot", "{folder}/s.nc", "--reference-file",
                                          "{folder}/s.nc"],
     r"--reference-file = .*s\.nc' is RESULT's path: the reference sweep would overwrite it"),
    ("plot --peak-tolerance 0", ["plot", "{folder}/s.nc", "--peak-tolerance", "0"],
     r"--peak-tolerance must be a finite number > 0"),
    ("plot --peak-tolerance nan", ["plot", "{folder}/s.nc", "--peak-tolerance", "nan"],
     r"--peak-tolerance must be a finite number > 0"),
    ("plot both tolerances", ["plot", "{folder}/s.nc", "--peak-tolerance", "0.1", "--tolerance",
                              "0.1"], r"give --peak-tolerance or its deprecated name"),
    ("plot --select without =", ["plot", "{folder}/s.nc", "--select", "tip_mass"],
     r"--select must be DIM=VALUE with a number"),
    ("plot --select not a dim", ["plot", "{folder}/s.nc", "--select", "hub_radius=1"],
     r"select names 'hub_radius', not a dim of the sweep"),
    ("plot --no-classify with a reference", ["plot", "{folder}/s.nc", "--no-classify",
                                             "--reference", "proposed"],
     r"--reference set the classification, which --no-classify skips"),
    ("plot --reference with --workers", ["plot", "{folder}/s.nc", "--reference", "proposed",
                                         "--workers", "2"],
     r"--workers set the exact beam's reference sweep; with --reference proposed none runs"),
    ("boundary --out a folder", ["boundary", "{folder}/b.toml", "--out", "{folder}/dir"],
     r"sweepbeam boundary: error: --out = .*dir' is a folder"),
]


@pytest.mark.parametrize("name,argv,pattern", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_the_commands_refuse_bad_input_before_computing(small, name, argv, pattern, capsys,
                                                        monkeypatch):
    from sweepbeam.cli import _boundary

    folder = small["folder"]
    (folder / "b.toml").write_text('support = "cantilever"\nformulations = ["linear"]\n'
                                   't_end = 1.0\n[grid]\nomega_s = [1.0, 2.0]\n')
    monkeypatch.setattr(sb.engine, "sweep", lambda *a, **k: pytest.fail("a sweep ran"))
    monkeypatch.setattr(_boundary, "trace_boundaries", lambda *a, **k: pytest.fail("traced"))
    with pytest.raises(SystemExit) as exc:
        main([arg.format(folder=folder) for arg in argv])
    assert exc.value.code == 2
    assert re.search(pattern, capsys.readouterr().err), name

