"""Classified sweeps and their maps: the paper's findings over a grid, not only at its two points."""
import os

import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam.campbell import first_bending_frequency
from sweepbeam.classify import DIVERGED, INACCURATE, status_fractions
from sweepbeam.cli import main
from sweepbeam.maps import plot_maps
from sweepbeam.netcdf import write_netcdf
from sweepbeam.scenes import PAPER_MATERIAL
from sweepbeam.stability import critical_speed

GRIDS = {
    "cantilever": dict(omega_s=[2.0, 5.0, 8.0], T_s=[5.0, 15.0], L=[8.0, 10.0]),
    "pinned": dict(omega_s=[1.0, 4.0, 7.0], T_s=[5.0, 15.0], L=[15.0, 20.0]),
}


@pytest.fixture(scope="module", params=["cantilever", "pinned"])
def classified(request):
    support = request.param
    config = dict(support=support, formulations=list(sb.FORMULATIONS), t_end=20.0,
                  output_interval=0.05, grid=GRIDS[support])
    result = sb.sweep(config, scheduler="threads", workers=2, progress=False)
    return sb.classify(result, scheduler="threads", workers=2)


def beam(length):
    return sb.Beam(L=length, **PAPER_MATERIAL)


def test_linear_divergence_boundary_falls_on_the_linear_prediction(classified):
    linear = classified.sel(formulation="linear")
    support = classified.attrs["support"]
    for length in classified.L.values:
        omega_cr = first_bending_frequency(beam(length), support)
        for omega in classified.omega_s.values:
            status = linear.status.sel(L=length, omega_s=omega).values
            # The grid's speeds sit >= 15 % from every critical speed, where divergence from the
            # spin-up's disturbance takes a few seconds: all or nothing within the 20 s run.
            if omega > omega_cr:
                assert (status == DIVERGED).all(), (length, omega)
            else:
                assert (status != DIVERGED).all(), (length, omega)


def test_proposed_is_ok_except_where_the_beam_swings_far(classified):
    # The reference is the exact beam.  The proposed method with the paper's modes stays within
    # the 5 % tolerance over the grid except at the fastest spin-up of the longest beam to the
    # highest speed, where von Karman's strain no longer holds (measured 10 % on the cantilever,
    # 6 % on the pinned beam; against the proposed method with more modes both were below 1 %).
    proposed = classified.sel(formulation="proposed")
    inaccurate = proposed.status == INACCURATE
    assert int(inaccurate.sum()) == 1
    assert bool(inaccurate.sel(omega_s=proposed.omega_s.max(), T_s=5.0, L=proposed.L.max()))
    assert status_fractions(classified, formulation="proposed")["diverged"] == 0.0


def test_naive_locks_on_the_cantilever_and_hdv_fails_on_the_pinned_beam(classified):
    support = classified.attrs["support"]
    if support == "cantilever":
        # Membrane locking: far too stiff in the spin-up wherever the beam deflects visibly;
        # the paper's agreeing pair (proposed, HDV) stays ok.
        assert status_fractions(classified, formulation="naive", omega_s=[5.0, 8.0])["inaccurate"] == 1.0
        assert status_fractions(classified, formulation="hdv")["ok"] == 1.0
        # Locking grows with the deflection: past 2 rad/s the naive error is 35-81 % (measured).
        assert float(classified.error.sel(formulation="naive", omega_s=[5.0, 8.0]).min()) > 0.3
    else:
        # HDV's free-end tension cannot represent the held beam's compression: wherever the
        # proposed beam buckles (above its buckling speed), HDV is inaccurate; naive agrees.
        for length in classified.L.values:
            buckling, _ = critical_speed(beam(length), "pinned", "proposed", 10.0)
            above = [w for w in classified.omega_s.values if w > 1.15 * buckling]
            assert above
            hdv = classified.status.sel(formulation="hdv", L=length, omega_s=above)
            assert (hdv == INACCURATE).all(), length
        # Naive agrees with the exact beam below the buckling speed (the paper: "proposed and
        # naive agree"); past it, in the post-buckled motion, it departs from the truth by up to
        # 25 % (median 9 %, measured) where the proposed method stays within 6 % (median 3 %).
        assert status_fractions(classified, formulation="naive", omega_s=[1.0])["ok"] == 1.0
        past = dict(omega_s=[4.0, 7.0])
        assert (float(classified.error.sel(formulation="naive", **past).median())
                > float(classified.error.sel(formulation="proposed", **past).median()))


def test_maps_and_the_plot_command_write_pngs(classified, tmp_path):
    paths = plot_maps(classified, str(tmp_path / "map"), lengths=[classified.L.values[-1]],
                      spin_up_times=[15.0])
    # A map with its four panels and legend is ~100 kB; an empty figure would be a few kB.
    assert len(paths) == 2 and all(os.path.getsize(p) > 10_000 for p in paths)
    # The CLI on a stored, already classified file (no new reference sweep).
    stored = write_netcdf(classified, tmp_path / "classified.nc")
    assert main(["plot", str(stored), "--no-classify", "-o", str(tmp_path / "cli")]) == 0
    assert len(list(tmp_path.glob("cli-*.png"))) == classified.L.size + classified.T_s.size
    # Re-classifying against a formulation of the file itself is cheap and keeps the statuses
    # of the rows that are their own reference.
    assert main(["plot", str(stored), "--reference", "proposed", "-o", str(tmp_path / "ref")]) == 0


def test_plot_command_reports_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["plot", str(tmp_path / "missing.nc")])
    assert exc.value.code == 2
    assert "does not exist" in capsys.readouterr().err


def test_classifying_twice_changes_nothing(classified):
    once = sb.classify(classified, reference="proposed")
    twice = sb.classify(once, reference="proposed")
    assert (once.status == twice.status).all()


def _maps_script():
    import stability_maps  # sweeps/ is on pytest's pythonpath (pyproject.toml)

    return stability_maps


def test_classify_takes_given_dynamics_unchanged(classified):
    from sweepbeam.classify import linearized_dynamics

    dynamics = linearized_dynamics(classified)
    again = sb.classify(classified, reference="proposed", dynamics=dynamics)
    assert (again.status == sb.classify(classified, reference="proposed").status).all()
    # What classify is given is what it uses (here: a step limit no scene can reach).
    scaled = dynamics.assign(omega_max=dynamics.omega_max * 0.0)
    assert float(sb.classify(classified, reference="proposed", dynamics=scaled).dt_omega_max.max()) == 0.0


def test_interpolated_dynamics_of_the_full_maps_stay_far_from_the_step_limit(classified, monkeypatch):
    from sweepbeam.classify import RK4_STEP_LIMIT, linearized_dynamics

    script = _maps_script()
    monkeypatch.setattr(script, "DYNAMICS_POINTS", 2)  # the grid's corners only: the worst case
    # omega_max only decides unstable_step (dt * omega_max > 2.83) and the default RK4 step puts
    # dt * omega_max at half of that: an interpolation error of a few tens of per cent cannot
    # flip a status.  Dynamic axial modes: omega_max is the top axial frequency, ~1/L (seen:
    # 4e-5 between the corners); condensed (the maps' setting): the top bending frequency of the
    # settled state, stiffened ~Omega_s^2 and changed by buckling (seen: 1.4 % cantilever, 13 %
    # pinned between the corners; the maps interpolate between 11 x 11 points).
    for axial in ("dynamic", "condensed"):
        sweep = classified.assign_attrs(axial=axial)  # linearized_dynamics reads only the grid
        coarse, exact = script.coarse_dynamics(sweep), linearized_dynamics(sweep)
        relative = abs(coarse.omega_max - exact.omega_max) / exact.omega_max
        assert float(relative.max()) < 0.25, axial
        assert coarse.stable_physics.dims == exact.stable_physics.dims
        if axial == "dynamic":  # the fixture's own steps
            assert float((classified.dt * coarse.omega_max).max()) < 0.6 * RK4_STEP_LIMIT


@pytest.mark.compile_heavy
def test_the_maps_script_runs_end_to_end(tmp_path, capsys, monkeypatch):
    # The script runs loops specialized for every formulation's mode counts: ~8 compilations of
    # a minute each from a cold cache.  Specialized loops give the generic loop's bits
    # (tests/test_specialize.py), so the generic condensed loop (one compilation, shared by every
    # formulation) runs the same script here.
    script = _maps_script()
    monkeypatch.setitem(script.RUN, "specialize", False)
    script.main(["--resolution", "4", "--work", str(tmp_path / "work"), "--docs",
                 str(tmp_path / "docs"), "--workers", "2"])
    printed = capsys.readouterr().out
    assert "total" in printed and "ms a scene" in printed
    names = sorted(p.name for p in (tmp_path / "docs").glob("*.png"))
    assert names == ["stability-map-cantilever-L10.png", "stability-map-cantilever-Ts15.png",
                     "stability-map-pinned-L20.png", "stability-map-pinned-Ts15.png"]
    # The naive scenes take the script's fixed step; the others the default one.
    classified = xr.open_dataset(tmp_path / "work" / "cantilever-Ts4-classified.nc")
    assert float(classified.dt.sel(formulation="naive").max()) == script.NAIVE_DT
    assert float(classified.dt.sel(formulation="linear").max()) > script.NAIVE_DT
