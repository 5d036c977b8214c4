"""Traced boundaries against the linearized critical speeds, and the bisection's bookkeeping.

The scenes that make a boundary sharp: constant spin (T_s = 0), the beam released at rest with
its probe deflected by a small perturbation eps along the first bending mode, run for t_end.
Near a critical speed Omega_c the first mode's stiffness is k = Omega_c^2 - Omega^2 per unit
modal mass (exactly, for the linear model: K22 and m22 are diagonal in the beam's own modes), so
above Omega_c the mode grows as eps_q cosh(sigma t) with sigma^2 = Omega^2 - Omega_c^2, and
crosses the divergence bound B (kernels/batch.py, modal amplitude per L) by t_end only if
sigma t_end >= acosh(B / eps_q).  The traced boundary therefore sits at
sqrt(Omega_c^2 + sigma*^2), sigma* = acosh(B / eps_q) / t_end, above Omega_c by
~sigma*^2 / (2 Omega_c): with eps = 1 mm and t_end = 300 s that is 1e-4 .. 1e-3 rad/s, the
order of the bisection's resolution.  The tests predict it and check the traced value.
"""
import math

import numpy as np
import pytest

import sweepbeam as sb
import sweepbeam.boundaries as boundaries_module
from sweepbeam.boundaries import BUCKLED, DIVERGED, OK, STABLE, STRAIGHT, UNSTABLE
from sweepbeam.cli import main
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import DIVERGENCE_BOUND
from sweepbeam.scenes import PAPER_MATERIAL
from sweepbeam.stability import settled_state

T_END = 300.0
EPS = 1e-3  # m
SCAN = {"start": 0.5, "stop": 16.0, "num": 8}


def config(support, formulation, lengths, t_end=T_END, axial="condensed", omega_s=SCAN):
    # Condensed axial modes: no axial transient at release, and steps set by the bending modes.
    return dict(support=support, formulations=[formulation], t_end=t_end, axial=axial,
                grid=dict(omega_s=omega_s, T_s=0.0, L=lengths))


def predicted_divergence(omega_c, support, length, t_end, eps=EPS):
    """sqrt(Omega_c^2 + sigma*^2): where cosh growth from eps reaches the bound by t_end."""
    sigma = math.acosh(DIVERGENCE_BOUND * length * _probe(support) / eps) / t_end
    return math.sqrt(omega_c**2 + sigma**2)


def _probe(support):
    modes = (2, 3, 2, 3) if support == "cantilever" else (2, 3, 3, 3)
    # The seed per L along mode 1 is eps / (L |phi_1(probe)|): 2 at the tip, 1 at the midpoint.
    return abs(build_model(support, "linear", *modes).probe_u2[0])


def linear_critical(support, lengths):
    """The linear model's critical speeds from its linearized matrices (sweepbeam.critical_speeds),
    independent of any integration."""
    cs = sb.critical_speeds(support, lengths=lengths, formulations=["linear"])
    return cs.critical_speed.sel(formulation="linear").values


def test_linear_cantilever_diverges_at_its_first_bending_frequency():
    lengths = [6.0, 10.0, 14.0, 20.0]
    ds = sb.trace_boundaries(config("cantilever", "linear", lengths), perturbation=EPS)
    omega_1 = linear_critical("cantilever", lengths)
    # The linearized critical speed is omega_1 = (beta_1 L)^2 sqrt(EI / rho L^4) (to the 1e-7
    # bisection of critical_speed and the 6 digits of beta_1 L).
    beam = [sb.Beam(L=x, **PAPER_MATERIAL) for x in lengths]
    assert np.allclose(omega_1, [1.87510407**2 * math.sqrt(b.c_bending) for b in beam], rtol=1e-6)
    for k, length in enumerate(lengths):
        line = ds.sel(formulation="linear", T_s=0.0, L=length)
        traced, half = float(line.boundary), 0.5 * float(line.bracket_width)
        assert half <= 0.5e-3 and int(line.status_below) == OK and int(line.status_above) == DIVERGED
        # Nothing grows below omega_1: the transition lies above it (within the bracket).
        assert traced + half >= omega_1[k]
        # The predicted offset (module docstring) is 8e-5 .. 1.1e-3 rad/s over these lengths.  The
        # seed's projection on the growing mode and the Coriolis coupling to the condensed axial
        # coordinates change the seed by far less than 10 %, which moves acosh(B/eps_q) ~ 13 by
        # < 1 %: a tenth of the offset is ample slack beyond the bracket.
        expected = predicted_divergence(omega_1[k], "cantilever", length, T_END)
        assert abs(traced - expected) <= half + 0.1 * (expected - omega_1[k]), (length, traced, expected)
        # A handful of scenes: 8 to bracket, then log2(2.2 rad/s / 1e-3) ~ 11-12 bisections.
        assert int(line.scenes) <= 8 + 12


def test_linear_cantilever_with_axial_inertia_diverges_between_omega_1_and_the_prediction():
    # Dynamic axial modes start unstretched: the release excites an axial oscillation whose
    # Coriolis force seeds the lateral mode beyond eps, so divergence can only come earlier than
    # the prediction from eps alone, never below omega_1.  t_end = 100 s (the step is ~50 times
    # smaller than the condensed one) makes the predicted offset 2.2e-3 rad/s.
    t_end = 100.0
    ds = sb.trace_boundaries(config("cantilever", "linear", [10.0], t_end, axial="dynamic"),
                       perturbation=EPS)
    line = ds.sel(formulation="linear", T_s=0.0, L=10.0)
    traced, half = float(line.boundary), 0.5 * float(line.bracket_width)
    omega_1 = linear_critical("cantilever", [10.0])[0]
    expected = predicted_divergence(omega_1, "cantilever", 10.0, t_end)
    assert omega_1 - half <= traced <= expected + half


def test_pinned_linear_divergence_and_proposed_buckling_at_the_critical_speeds():
    lengths = [15.0, 20.0]
    cs = sb.critical_speeds("pinned", lengths=lengths, formulations=["linear", "proposed"])
    linear = sb.trace_boundaries(config("pinned", "linear", lengths, omega_s={"start": 0.5, "stop": 8.0, "num": 8}),
                           perturbation=EPS)
    for k, length in enumerate(lengths):
        line = linear.sel(formulation="linear", T_s=0.0, L=length)
        traced, half = float(line.boundary), 0.5 * float(line.bracket_width)
        omega_c = float(cs.critical_speed.sel(formulation="linear", L=length))
        expected = predicted_divergence(omega_c, "pinned", length, T_END)
        assert traced + half >= omega_c
        assert abs(traced - expected) <= half + 0.1 * (expected - omega_c), (length, traced, expected)

    # The proposed beam buckles instead of diverging: above the buckling speed Omega_b the
    # released beam falls into its post-buckled well.  With zero velocity at the (near) saddle
    # its energy is ~0, so (quartic double well) it swings out to sqrt(2) times the well's
    # deflection a_w(Omega) ~ sqrt(Omega - Omega_b).  A scene is "buckled" when |u2| exceeds D;
    # the traced boundary is where sqrt(2) a_w = D (growth is not the limit: sigma t_end ~ 12 there
    # against acosh(D / eps) = 5.3).  D = 1 mm puts it ~3e-4 rad/s above Omega_b.
    eps, deflection = 1e-5, 1e-3
    buckled = sb.trace_boundaries(config("pinned", "proposed", lengths, omega_s={"start": 0.5, "stop": 8.0, "num": 8}),
                            status="buckled", perturbation=eps, deflection=deflection)
    for length in lengths:
        line = buckled.sel(formulation="proposed", T_s=0.0, L=length)
        traced, half = float(line.boundary), 0.5 * float(line.bracket_width)
        assert (int(line.status_below), int(line.status_above)) == (STRAIGHT, BUCKLED)
        omega_b = float(cs.critical_speed.sel(formulation="proposed", L=length))
        beam = sb.Beam(L=length, **PAPER_MATERIAL)
        low, high = omega_b, omega_b + 0.05  # bisect sqrt(2) a_w(Omega) = D on the static wells
        while high - low > 1e-7:
            mid = 0.5 * (low + high)
            well = abs(settled_state(beam, "pinned", "proposed", mid).u2_probe)
            low, high = (mid, high) if math.sqrt(2.0) * well < deflection else (low, mid)
        expected = 0.5 * (low + high)
        assert traced + half >= omega_b
        # Slack: the quartic picture of the well and the seed's own energy (eps / a_w ~ 1e-2)
        # move the turning point by a few per cent, the offset (~3e-4 rad/s) by twice that.
        assert abs(traced - expected) <= half + 0.2 * (expected - omega_b), (length, traced, expected)


def test_linearized_instability_is_the_critical_speed():
    lengths = [10.0, 20.0]
    ds = sb.trace_boundaries(dict(support="pinned", formulations=["proposed", "hdv"],
                            grid=dict(omega_s={"start": 0.5, "stop": 12.0, "num": 8}, T_s=0.0, L=lengths)),
                       status="unstable", resolution=1e-4)
    cs = sb.critical_speeds("pinned", lengths=lengths, formulations=["proposed"])
    for length in lengths:
        line = ds.sel(formulation="proposed", T_s=0.0, L=length)
        # critical_speed bisects to 1e-7 relative: the bracket is the whole tolerance.
        assert abs(float(line.boundary) - float(cs.critical_speed.sel(formulation="proposed", L=length))) \
            <= 0.5 * float(line.bracket_width)
        assert (int(line.status_below), int(line.status_above)) == (STABLE, UNSTABLE)
    # HDV's free-end tension never lets the held beam lose stability: no boundary on the line.
    hdv = ds.sel(formulation="hdv")
    assert hdv.boundary.isnull().all() and (hdv.status_below == STABLE).all()
    assert (hdv.status_above == STABLE).all() and (hdv.bracket_width.isnull()).all()
    for name in ("boundary", "bracket_width"):
        assert ds[name].attrs["units"] == "rad/s"
    assert ds.boundary.dims == ("formulation", "T_s", "L")


def test_each_round_is_one_batch_over_all_lines(monkeypatch):
    calls = []
    real = boundaries_module.integrate_batch

    def counting(model, method, c_axial, *args, **options):
        calls.append(c_axial.size)
        return real(model, method, c_axial, *args, **options)

    monkeypatch.setattr(boundaries_module, "integrate_batch", counting)
    lengths = [8.0, 10.0, 12.0]
    ds = sb.trace_boundaries(config("cantilever", "linear", lengths, t_end=30.0), perturbation=EPS,
                       resolution=1e-2, workers=2)
    rounds = ds.attrs["rounds"]
    # One warm-up scene, then every round (the scan, then each bisection) splits one batch of
    # all unfinished lines into one piece per worker: never one kernel call per scene.
    assert calls[0] == 1 and len(calls) == 1 + 2 * rounds
    assert sum(calls[1:]) == int(ds.scenes.sum())
    assert calls[1] + calls[2] == 8 * len(lengths)


@pytest.mark.parametrize("settings, match", [
    (dict(along="omega"), "along"),
    (dict(status="inaccurate"), "status"),
    (dict(resolution=0.0), "resolution"),
    (dict(resolution=float("nan")), "resolution"),
    (dict(resolution=100.0), "resolution"),
    (dict(perturbation=-1e-3), "perturbation"),
    (dict(status="buckled"), "deflection"),
    (dict(status="buckled", perturbation=1e-3, deflection=1e-4), "deflection"),
    (dict(status="unstable", along="T_s"), "along"),
    (dict(along="L"), "grid.L"),
    (dict(workers=0), "workers"),
])
def test_bad_input_names_the_parameter(settings, match):
    cfg = config("cantilever", "linear", [10.0], t_end=1.0)
    cfg["grid"]["T_s"] = [0.0, 5.0]
    with pytest.raises(ValueError, match=match):
        sb.trace_boundaries(cfg, **settings)


def test_bad_config_names_the_key():
    with pytest.raises(ValueError, match="grid.omega_s"):
        sb.trace_boundaries(dict(support="cantilever", grid=dict(omega_s=[-1.0, 2.0])))
    with pytest.raises(ValueError, match="formulations must name fixed models"):
        sb.trace_boundaries(dict(support="cantilever", grid=dict(omega_s=[1.0, 2.0])))


def test_boundary_command_writes_netcdf_and_reports_bad_input(tmp_path, capsys):
    import xarray as xr

    path = tmp_path / "line.toml"
    path.write_text('support = "cantilever"\nformulations = ["linear"]\nt_end = 30.0\n'
                    'axial = "condensed"\n[grid]\nomega_s = { start = 1, stop = 8, num = 4 }\n'
                    'T_s = 0\nL = 10\n')
    out = tmp_path / "line.nc"
    assert main(["boundary", str(path), "--perturbation", "1e-3", "--resolution", "0.01",
                 "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "linear: diverged boundary in omega_s (rad/s)" in printed and "L = 10" in printed
    with xr.open_dataset(out, engine="netcdf4") as ds:
        # t_end = 30 s: the predicted offset above omega_1 = 3.798 rad/s is ~0.1 rad/s.
        assert 3.79 < float(ds.boundary.squeeze()) < 3.95 and ds.boundary.attrs["units"] == "rad/s"
    with pytest.raises(SystemExit) as exc:
        main(["boundary", str(path), "--resolution", "-1"])
    assert exc.value.code == 2 and "resolution" in capsys.readouterr().err


def test_boundary_is_drawn_on_the_map(tmp_path):
    from sweepbeam.maps import draw_boundary, plot_maps
    from sweepbeam.plots import new_figure

    grid = dict(omega_s=[2.0, 4.0, 6.0], T_s=0.0, L=[8.0, 10.0, 12.0])
    cfg = dict(support="cantilever", formulations=["linear", "hdv"], t_end=30.0, axial="condensed",
               grid=grid)
    result = sb.sweep(cfg, progress=False, scheduler="threads", workers=1)
    bounds = sb.trace_boundaries({**cfg, "grid": {**grid, "omega_s": SCAN}}, perturbation=EPS,
                           resolution=1e-2)
    paths = plot_maps(result, str(tmp_path / "map"), boundaries=bounds)
    assert len(paths) == 1 and paths[0].endswith("map-Ts0.png")
    _, ax = new_figure()
    line = draw_boundary(ax, bounds, "linear", "omega_s", "L", T_s=0.0)
    assert np.allclose(line.get_xdata(), bounds.boundary.sel(formulation="linear", T_s=0.0))
    assert np.allclose(line.get_ydata(), grid["L"])
    # Another T_s than the traced one is another map's boundary: nothing drawn.
    assert draw_boundary(ax, bounds, "linear", "omega_s", "L", T_s=15.0) is None
