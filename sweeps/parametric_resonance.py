"""Parametric resonance under a speed ripple: instability tongues over (omega_p, epsilon) for the
linear and proposed models (docs/stability.md, "Parametric resonance under a speed ripple").

The paper's cantilever (L = 10 m, omega_1 = 3.80 rad/s) spun up over T_s to Omega_0 and then
rippled, Omega(t) = s(t) (1 + eps sin(omega_p t)).  In the spinning frame the linear model's first
mode is a Mathieu oscillator, q'' + (omega_1^2 - Omega^2) q = -Omega' S2, whose stiffness is
pumped at omega_p by -2 eps Omega_0^2 sin(omega_p t): its principal tongue is
|omega_p - 2 w0| < eps Omega_0^2 / w0 (first order in eps), w0^2 = omega_1^2 - Omega_0^2, with
growth rate sigma = eps Omega_0^2 / (2 w0) at its centre.  The proposed model's centrifugal
stiffening (+1.19 Omega^2 of the first mode, against the -Omega^2 softening) leaves a pumping of
only ~0.19 of that about a higher frequency.  Both models also resonate, undamped, with the
Euler load -Omega' S2 at omega_p = w0: the linear one without bound, the proposed one until the
tip swings past L, out of the model's range (docs/stability.md).

Every scene runs through integrate_batch, one batch per formulation (not the sweep engine).

    python sweeps/parametric_resonance.py     # writes docs/parametric-resonance.png (~8 min loaded)
"""
import argparse
import math
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.drive import drive_rows
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import N_SUMMARY, RK4, STATUS_DIVERGED, STEADY_STD, integrate_batch
from sweepbeam.plots import new_figure
from sweepbeam.scenes import PAPER_MATERIAL
from sweepbeam.steps import step_and_stride, step_frequencies

BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)
OMEGA_0 = 2.0          # rad/s, about half the linear model's critical speed
T_S = 15.0             # s, the spin-up before (and under) the ripple
T_END = 200.0          # s: sigma t ~ 10 at eps = 0.2 in the linear tongue
MODES = (2, 3, 2, 3)


def first_frequency():
    """omega_1 of the cantilever at rest (rad/s)."""
    return 1.875104068711961**2 * math.sqrt(BEAM.c_bending)


def mathieu_tongue(eps):
    """The linear model's principal tongue, (lower, upper) omega_p, to first order in eps."""
    w0 = math.sqrt(first_frequency()**2 - OMEGA_0**2)
    half = eps * OMEGA_0**2 / w0
    return 2 * w0 - half, 2 * w0 + half


def run_grid(formulation, omega_p, eps):
    """The standard deviation of u2 (m) after the spin-up (the steady statistics of a ripple
    start at T_s; inf where diverged) and the status of every (eps, omega_p) scene, and dt."""
    model = build_model("cantilever", formulation, *MODES, axial="condensed")
    scenes = [sb.Scene(BEAM, "cantilever", sb.Ripple(OMEGA_0, e, w, T_S), T_END)
              for e in eps for w in omega_p]
    drives, table = drive_rows(scenes)
    # One step for all: the default of the fastest scene (the largest peak speed).
    w_axial, w_bend = step_frequencies(model, BEAM.c_axial, BEAM.c_bending,
                                       OMEGA_0 * (1 + max(eps)), "cantilever", MODES, True,
                                       "condensed")
    dt, stride = step_and_stride("rk4", None, w_axial, w_bend, 0.01)
    n = len(scenes)
    n_out = int(round(T_END / (dt * stride))) + 1
    summary, status = np.empty((n, N_SUMMARY)), np.empty(n, np.int8)
    none = np.empty((n, 0))  # no histories: the summary is what the map shows
    integrate_batch(model, RK4, np.full(n, BEAM.c_axial), np.full(n, BEAM.c_bending), drives,
                    table, np.full(n, dt), np.full(n, stride, np.int64), np.full(n, BEAM.L),
                    np.zeros((n, 2 * (MODES[0] + MODES[1]))), n_out, none, none.copy(),
                    summary, status, np.empty(n, np.int64), np.empty(n))
    peak = summary[:, STEADY_STD].copy()
    peak[status == STATUS_DIVERGED] = np.inf
    shape = (len(eps), len(omega_p))
    return peak.reshape(shape), status.reshape(shape), dt


def figure(path, omega_p, eps, results):
    fig, axes = new_figure(1, 2, figsize=(10, 4.2), sharey=True)
    for ax, (formulation, (peak, status, dt)) in zip(axes, results.items()):
        shown = np.log10(np.clip(np.where(np.isfinite(peak), peak, 10 * BEAM.L), 1e-5, None))
        mesh = ax.pcolormesh(omega_p, eps, shown, shading="nearest", vmin=-4, vmax=2,
                             cmap="viridis")
        if (status == STATUS_DIVERGED).any():
            ax.contour(omega_p, eps, (status == STATUS_DIVERGED).astype(float), levels=[0.5],
                       colors="w", linewidths=1.2)
        if formulation == "linear":
            lo, hi = zip(*(mathieu_tongue(e) for e in eps))
            ax.plot(lo, eps, "r--", lw=1, label="Mathieu's principal tongue (1st order)")
            ax.plot(hi, eps, "r--", lw=1)
            ax.legend(loc="upper right", fontsize=8)
        ax.set_title(f"{formulation} (condensed RK4, dt {dt * 1e3:.0f} ms)")
        ax.set_xlabel("ripple frequency omega_p (rad/s)")
    axes[0].set_ylabel("ripple amplitude eps")
    fig.colorbar(mesh, ax=axes, label="log10 std of u2 after the spin-up (m); white: diverged")
    fig.suptitle(f"cantilever L = {BEAM.L:g} m, Omega = s(t) (1 + eps sin omega_p t), "
                 f"Omega_0 = {OMEGA_0:g} rad/s, T_s = {T_S:g} s, {T_END:g} s")
    fig.savefig(path, dpi=120)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent.parent / "docs"
                                             / "parametric-resonance.png"))
    parser.add_argument("--resolution", type=int, default=1,
                        help="grid refinement factor (1: 81 x 16 scenes per formulation)")
    args = parser.parse_args(argv)
    omega_p = np.linspace(2.0, 10.0, 80 * args.resolution + 1)
    eps = np.linspace(0.0, 0.3, 15 * args.resolution + 1)
    results = {f: run_grid(f, omega_p, eps) for f in ("linear", "proposed")}
    for formulation, (peak, status, _) in results.items():
        print(f"{formulation:9s} diverged {int((status == STATUS_DIVERGED).sum())} of "
              f"{status.size}; finite std of u2 up to {np.max(peak[np.isfinite(peak)]):.3g} m")
    print(f"Mathieu tongue at eps = 0.2: {mathieu_tongue(0.2)[0]:.3f} - "
          f"{mathieu_tongue(0.2)[1]:.3f} rad/s")
    print(f"-> {figure(args.out, omega_p, eps, results)}")


if __name__ == "__main__":
    main()
