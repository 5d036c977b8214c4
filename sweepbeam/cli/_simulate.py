"""``sweepbeam simulate``: one scene to a netCDF file and a PNG of the probe history."""
import os

from ..auto import AUTO, DEFAULT_TOLERANCE
from ..formulations import ALL_FORMULATIONS, AXIAL_MODELS, EXACT
from ..netcdf import write_netcdf
from ..plots import plot_histories
from ..scenes import (PAPER_MATERIAL, PAPER_T_END, BaseAcceleration, Beam, ConstantSpin, Ripple,
                      Scene, Slew, SpinUp, TabulatedSpin, paper_example)
from ..simulate import INTEGRATORS, simulate
from .._validation import output_path
from ._options import HelpFormatter, add_max_steps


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
    p.add_argument("--spin", choices=SPIN_KINDS, default=None,
                   help="spin history: spin_up (eq. 42 over --t-s), constant (Omega_s from "
                        "t = 0), slew (spin-up, --t-coast at Omega_s, spin-down to rest), ripple "
                        "(Omega_s (1 + --ripple-amplitude sin(--ripple-frequency t)) after a "
                        "spin-up over --t-s, default 0), tabulated (--spin-table); default "
                        "spin_up, or constant with --t-s 0")
    p.add_argument("--t-coast", type=float, default=None, help="slew: coast time (s), default 0")
    p.add_argument("--ripple-amplitude", type=float, default=None,
                   help="ripple: relative amplitude, in [0, 1)")
    p.add_argument("--ripple-frequency", type=float, default=None,
                   help="ripple: angular frequency (rad/s)")
    p.add_argument("--spin-table", default=None,
                   help="tabulated: CSV of t (s), omega (rad/s), times from 0 increasing")
    p.add_argument("--base-acceleration", type=float, nargs=3, metavar=("AX", "AY", "AZ"),
                   default=None, help="the base's acceleration (m/s^2, inertial frame; AZ along "
                                      "the spin axis, flapwise only), times cos(--base-frequency t)")
    p.add_argument("--base-frequency", type=float, default=0.0,
                   help="angular frequency of the base acceleration (rad/s); 0 is constant")
    p.add_argument("--t-end", type=float, default=PAPER_T_END, help="end time (s)")
    # The beam's body (docs/model.md, "Hub, tip body, damping and flapwise bending"); the
    # Scene checks each value and names it in its error.
    p.add_argument("--hub-radius", type=float, default=0.0, help="hub radius R (m)")
    p.add_argument("--tip-mass", type=float, default=0.0, help="tip mass m_t (kg), cantilever")
    p.add_argument("--tip-inertia", type=float, default=0.0,
                   help="tip body's moment of inertia J_t (kg m^2), cantilever")
    p.add_argument("--damping-ratio", type=float, default=0.0,
                   help="damping ratio zeta of the first bending mode (Kelvin-Voigt), in [0, 1)")
    p.add_argument("--bending", choices=("chordwise", "flapwise"), default="chordwise",
                   help="bending plane: in the spin plane (the paper's) or along the spin axis")
    p.add_argument("--formulation", choices=ALL_FORMULATIONS + (AUTO,), action="append",
                   dest="formulations",
                   help="elastic model, default auto (it chooses the modes, axial model, "
                        "integrator and step, or the exact beam, to meet --tolerance); repeat "
                        "the option to run several (all on one plot); exact is the fully "
                        "nonlinear beam (docs/exact.md)")
    p.add_argument("--elements", type=int, default=None,
                   help="cable elements of the exact beam; default converged (16)")
    p.add_argument("--tolerance", type=float, default=None,
                   help="relative error of the probe's peak and history that auto aims at "
                        f"(default {DEFAULT_TOLERANCE:g}); auto only")
    p.add_argument("--modes", type=int, nargs=4, metavar=("MU1", "MU2", "NU1", "NU2"),
                   help="axial modes, bending modes, axial strain and curvature functions; "
                        "default the paper's (2 3 2 3 cantilever, 2 3 3 3 pinned)")
    p.add_argument("--no-constant-strain", action="store_true",
                   help="drop the constant axial strain function (pinned beam ablation)")
    p.add_argument("--integrator", choices=tuple(INTEGRATORS), default=None,
                   help="fixed formulations only, default rk4; rk4: fixed-step classical "
                        "Runge-Kutta (stable for dt * omega_max < "
                        "2.785, omega_max the model's highest frequency); newmark: average "
                        "acceleration with Newton iterations (unconditionally stable)")
    p.add_argument("--axial", choices=AXIAL_MODELS, default=None,
                   help="axial modes with their inertia (the default), or condensed "
                        "quasi-statically (the RK4 step is then set by the bending alone); "
                        "fixed formulations only")
    p.add_argument("--specialize", action="store_true",
                   help="compile the step loop for the mode counts: same results, faster steps, "
                        "one compilation (cached on disk) per mode set")
    p.add_argument("--dt", type=float, default=None,
                   help="time step (s); default from the model's highest frequency")
    p.add_argument("--output-every", type=int, default=None,
                   help="output stride in steps; default one sample per 10 ms (t_end must be a "
                        "whole number of samples)")
    add_max_steps(p, "a run")
    p.add_argument("--out", default="sweepbeam-simulate.nc", help="netCDF file (one per "
                   "formulation: -FORMULATION is inserted before the extension when several "
                   "run)")
    p.add_argument("--plot", default=None,
                   help="PNG of the probe history; default OUT with .png for .nc")
    p.set_defaults(func=run)


def scene_from_args(args):
    if args.example:
        base = paper_example(args.example, t_end=args.t_end)
        support = args.support or base.support
        length = args.length if args.length is not None else base.beam.L
    else:
        if args.support is None or args.length is None:
            raise ValueError("--support and --length are required without --example")
        support, length = args.support, args.length
    beam = Beam(rho=args.rho, E=args.E, A=args.A, I=args.I, L=length)
    base = None
    if args.base_acceleration is not None:
        base = BaseAcceleration(*args.base_acceleration, frequency=args.base_frequency)
    elif args.base_frequency != 0.0:
        raise ValueError("--base-frequency needs --base-acceleration")
    return Scene(beam, support, spin_from_args(args), args.t_end, base=base,
                 hub_radius=args.hub_radius, tip_mass=args.tip_mass,
                 tip_inertia=args.tip_inertia, damping_ratio=args.damping_ratio,
                 bending=args.bending)


SPIN_KINDS = ("spin_up", "constant", "slew", "ripple", "tabulated")
# The options of each spin kind beyond --omega-s and --t-s.
_SPIN_OPTIONS = {"slew": ("t_coast",), "ripple": ("ripple_amplitude", "ripple_frequency"),
                 "tabulated": ("spin_table",)}


def spin_from_args(args):
    kind = args.spin or ("constant" if args.t_s == 0 else "spin_up")
    for other, names in _SPIN_OPTIONS.items():
        for name in names:
            if other != kind and getattr(args, name) is not None:
                raise ValueError(f"--{name.replace('_', '-')} applies to --spin {other} only; "
                                 f"got --spin {kind}")
    if kind == "tabulated":
        if args.spin_table is None:
            raise ValueError("--spin tabulated needs --spin-table CSV")
        if args.omega_s is not None or args.t_s is not None:
            raise ValueError("--omega-s and --t-s do not apply to --spin tabulated (the table "
                             "sets the speed)")
        return TabulatedSpin.from_csv(args.spin_table)
    omega_s = 6.0 if args.omega_s is None else args.omega_s
    if kind == "constant":
        if args.t_s not in (None, 0.0):
            raise ValueError(f"--t-s does not apply to --spin constant; got {args.t_s!r}")
        return ConstantSpin(omega_s)
    if kind == "ripple":
        for name in _SPIN_OPTIONS["ripple"]:
            if getattr(args, name) is None:
                raise ValueError(f"--spin ripple needs --{name.replace('_', '-')}")
        return Ripple(omega_s, args.ripple_amplitude, args.ripple_frequency,
                      0.0 if args.t_s is None else args.t_s)
    t_s = 15.0 if args.t_s is None else args.t_s
    if kind == "slew":
        return Slew(omega_s, t_s, 0.0 if args.t_coast is None else args.t_coast)
    return SpinUp(omega_s, t_s)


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
    results = []
    if args.tolerance is not None and AUTO not in formulations:
        raise ValueError("--tolerance applies to --formulation auto only")
    if formulations == [AUTO]:
        fixed = [f"--{name.replace('_', '-')}" for name in ("modes", "integrator", "axial", "dt",
                                                            "output_every", "elements")
                 if getattr(args, name) is not None]
        fixed += ["--no-constant-strain"] if args.no_constant_strain else []
        if fixed:
            raise ValueError(f"{', '.join(fixed)} fix a model: they do not apply to --formulation "
                             f"auto (the default); add --formulation proposed (or another)")
    for formulation in formulations:
        if formulation == AUTO:
            # auto chooses modes, step and axial model itself: the fixed models' options stay out
            ds = simulate(scene, formulation=AUTO, tolerance=args.tolerance,
                          specialize=True if args.specialize else None, max_steps=args.max_steps)
        else:
            ds = simulate(scene, formulation=formulation, modes=args.modes,
                          integrator=args.integrator or "rk4", dt=args.dt,
                          output_every=args.output_every,
                          constant_strain=not args.no_constant_strain,
                          axial=args.axial or "dynamic",
                          specialize=args.specialize, max_steps=args.max_steps,
                          elements=args.elements if formulation == EXACT else None)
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
