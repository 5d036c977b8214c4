"""``sweepbeam simulate``: one scene to a netCDF file and a PNG of the probe history."""
import os

from ..netcdf import write_netcdf
from ..plots import plot_histories
from ..engine._grid import (SPIN_KINDS, applicable, defaults, first_bad_scalar, load_table,
                            make_scene)
from ..scenes import BENDING_PLANES, PAPER_MATERIAL, PAPER_T_END, paper_example
from ..simulate import simulate
from .._options import (AUTO, EVERY, SIMULATE_OPTIONS, add_flags, given_flags,
                        options_for_each)
from .._validation import output_path
from ._help import HelpFormatter


def add_parser(sub):
    p = sub.add_parser(
        "simulate", formatter_class=HelpFormatter,
        help="integrate one scene; write its probe history (netCDF) and a plot (PNG)",
        description="Integrate one scene. Units: lengths m, rho kg/m, E Pa, A m^2, I m^4, "
                    "omega rad/s, times s. The probe is the free end of a cantilever and the "
                    "midpoint of a pinned beam; u2 is its lateral deflection in m.")
    p.add_argument("--example", type=int, choices=(1, 2),
                   help="the paper's example (1: cantilever L=10 m; 2: pinned L=20 m); "
                        "other scene options then override its values")
    p.add_argument("--support", choices=("cantilever", "pinned"), default=None,
                   help="cantilever (clamped-free) or pinned (both ends pinned and held axially)")
    p.add_argument("--length", "-L", type=float, default=None, help="beam length L (m)")
    for name, unit in (("rho", "kg/m"), ("E", "Pa"), ("A", "m^2"), ("I", "m^4")):
        p.add_argument(f"--{name}", type=float, default=PAPER_MATERIAL[name],
                       help=f"{name} ({unit})")
    p.add_argument("--omega-s", type=float, default=None,
                   help="final spin speed Omega_s (rad/s); default 6 (the paper's)")
    p.add_argument("--t-s", type=float, default=None,
                   help="spin-up time T_s (s) of eq. 42; 0 spins at Omega_s from t = 0; default 15 (the paper's)")
    p.add_argument("--spin", choices=SPIN_KINDS, default="spin_up",
                   help="spin history: spin_up (eq. 42 to Omega_s over T_s), constant (Omega_s "
                        "from t = 0), slew (spin-up, coast for --t-coast, brake over T_s), "
                        "ripple (Omega_s (1 + a sin(w t)) after a spin-up over T_s), tabulated "
                        "(--spin-table)")
    p.add_argument("--t-coast", type=float, default=None,
                   help="slew: coast time at Omega_s (s); default 0")
    p.add_argument("--ripple-amplitude", type=float, default=None,
                   help="ripple: relative amplitude a, in [0, 1) (1); default 0")
    p.add_argument("--ripple-frequency", type=float, default=None,
                   help="ripple: angular frequency w (rad/s); default 0")
    p.add_argument("--spin-table", default=None, metavar="CSV",
                   help="tabulated: a CSV file of t (s) and omega (rad/s), from t = 0; no "
                        "default")
    p.add_argument("--hub-radius", type=float, default=None,
                   help="hub radius R, the root's distance from the spin axis (m); default 0")
    p.add_argument("--tip-mass", type=float, default=None,
                   help="tip mass m_t at the free end of a cantilever (kg); default 0")
    p.add_argument("--tip-inertia", type=float, default=None,
                   help="tip body's moment of inertia J_t about the tip (kg m^2); default 0")
    p.add_argument("--damping-ratio", type=float, default=None,
                   help="damping ratio zeta of the first bending mode at rest, in [0, 1) "
                        "(stiffness proportional) (1); default 0")
    p.add_argument("--bending", choices=BENDING_PLANES, default="chordwise",
                   help="chordwise: in the spin plane (the paper's); flapwise: along the spin "
                        "axis")
    for axis in ("x", "y", "z"):
        p.add_argument(f"--base-a{axis}", type=float, default=None,
                       help=f"base acceleration amplitude along {AXES[axis]} (m/s^2); default 0")
    p.add_argument("--base-frequency", type=float, default=None,
                   help="angular frequency of the base acceleration, a(t) = a cos(w t) "
                        "(rad/s); default 0 (constant)")
    p.add_argument("--t-end", type=float, default=PAPER_T_END, help="end time (s)")
    p.add_argument("--formulation", choices=EVERY, action="append",
                   dest="formulations",
                   help="elastic model, default auto (it chooses the modes, axial model, "
                        "integrator and step, or the exact beam, to meet --tolerance); repeat "
                        "the option to run several (all on one plot; each gets the options "
                        "below that apply to it); exact is the fully nonlinear beam "
                        "(docs/exact.md)")
    # The run options from the table (sweepbeam/_options.py; docs/options.md).
    add_flags(p, SIMULATE_OPTIONS)
    p.add_argument("--out", default="sweepbeam-simulate.nc", help="netCDF file (one per "
                   "formulation: -FORMULATION is inserted before the extension when several "
                   "run)")
    p.add_argument("--plot", default=None,
                   help="PNG of the probe history; default OUT with .png for .nc")
    p.set_defaults(func=run)


# The scene options beyond the beam and the spin speed: flag -> scalar (engine/_grid.py).
SCENE_FLAGS = {"--t-coast": "T_coast", "--ripple-amplitude": "ripple_amplitude",
               "--ripple-frequency": "ripple_frequency", "--hub-radius": "hub_radius",
               "--tip-mass": "tip_mass", "--tip-inertia": "tip_inertia",
               "--damping-ratio": "damping_ratio", "--base-ax": "base_ax",
               "--base-ay": "base_ay", "--base-az": "base_az",
               "--base-frequency": "base_frequency"}
AXES = {"x": "inertial x", "y": "inertial y", "z": "the spin axis (flapwise only)"}


def scene_from_args(args):
    """The Scene of the options; a bad value is one line naming its flag."""
    if args.example:
        base = paper_example(args.example, t_end=args.t_end)
        support = args.support or base.support
        length = args.length if args.length is not None else base.beam.L
    else:
        if args.support is None or args.length is None:
            raise ValueError("--support and --length are required without --example")
        support, length = args.support, args.length
    flags = {"omega_s": "--omega-s", "T_s": "--t-s", "L": "--length",
             **{name: f"--{name}" for name in ("rho", "E", "A", "I")},
             **{name: flag for flag, name in SCENE_FLAGS.items()}}
    values = {name: value for name, value in defaults(support).items()
              if name in applicable(args.spin)}
    given = dict(omega_s=args.omega_s, T_s=args.t_s, L=length, rho=args.rho, E=args.E, A=args.A,
                 I=args.I, **{name: getattr(args, flag[2:].replace("-", "_"))
                               for flag, name in SCENE_FLAGS.items()})
    for name, value in given.items():
        if value is None:
            continue
        if name not in values:
            raise ValueError(f"{flags[name]} does not apply to --spin {args.spin}")
        values[name] = value
    if (args.spin_table is not None) != (args.spin == "tabulated"):
        raise ValueError("--spin-table is required with --spin tabulated, and only there")
    table = None
    if args.spin == "tabulated":
        try:
            table = load_table("--spin-table", args.spin_table)
        except ValueError as err:
            raise ValueError(f"--spin-table: {err}") from None
    if args.spin == "spin_up" and values["T_s"] < 0:  # the grid's rule: 0 is constant spin
        raise ValueError(f"--t-s must be a finite number >= 0 (s); got {values['T_s']!r}")
    try:
        return make_scene(support, args.t_end, args.spin, table, args.bending, values)
    except ValueError:
        name, err = first_bad_scalar(support, args.t_end, args.spin, table, args.bending, values)
        if name is None:
            raise
        raise ValueError(f"{flags[name]} = {values[name]!r}: {err}") from None


def output_paths(out, formulations, plot):
    """The netCDF file of each formulation and the PNG, checked before anything runs (a path
    that cannot be written would lose the result).  Only the extension of the file name is
    replaced: ``a.nc.d/x.nc`` gives ``a.nc.d/x-proposed.nc``."""
    out = output_path("--out", out)
    stem, ext = os.path.splitext(out)
    ext = ext or ".nc"
    files = {f: (out if len(formulations) == 1 else f"{stem}-{f}{ext}") for f in formulations}
    for path in files.values():
        output_path("--out", path)
    return files, output_path("--plot", plot or stem + ".png")


def run(args):
    scene = scene_from_args(args)
    formulations = list(dict.fromkeys(args.formulations or [AUTO]))
    files, plot = output_paths(args.out, formulations, args.plot)
    # Only the options given pass on, to the formulations they apply to.
    options = options_for_each(given_flags(args, SIMULATE_OPTIONS), formulations)
    results = []
    for formulation in formulations:
        ds = simulate(scene, formulation, **options[formulation])
        out = files[formulation]
        write_netcdf(ds, out)
        results.append(ds)
        print(f"{formulation:9s} {ds.attrs['status']:13s} min u2 = "
              f"{float(ds.u2_probe.min()):+.5f} m  dt = {ds.attrs['dt']:.3g} s  kernel "
              f"{ds.attrs['kernel_time'] * 1e3:.1f} ms  -> {out}")
        if formulation == AUTO:
            print(f"{'':9s} model {ds.attrs['model']}, error estimate "
                  f"{ds.attrs['error_estimate']:.2g} (tolerance {ds.attrs['tolerance']:g}); "
                  f"{ds.attrs['strain_model_check']}")
    os.makedirs(os.path.dirname(os.path.abspath(plot)), exist_ok=True)
    plot_histories(results, plot)
    print(f"plot -> {plot}")
