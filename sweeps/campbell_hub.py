"""A Campbell diagram over the hub radius ratio delta = R / L, and critical speeds against delta.

    python sweeps/campbell_hub.py        # docs/campbell-hub.png, tables printed as Markdown

The cantilever's bending frequencies at constant spin (proposed method, modes (6, 8, 6, 8),
the straight state's linearization, sweepbeam.stability) against gamma = Omega sqrt(rho L^4 / EI),
flapwise and chordwise, for several delta; beside them the critical speeds that move with the
body: the linear model's with a tip mass, and the held pinned beam's buckling speed with a hub.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam import stability as st
from sweepbeam.body import Body
from sweepbeam.campbell import first_bending_frequency
from sweepbeam.plots import new_figure
from sweepbeam.scenes import PAPER_MATERIAL

DELTAS = (0.0, 0.5, 1.0, 2.0)
GAMMAS = np.linspace(0.0, 12.0, 49)
MODES = (6, 8, 6, 8)
BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)
SCALE = np.sqrt(BEAM.c_bending)


def body(delta=0.0, mu=0.0, bending="chordwise"):
    return Body(delta, mu, 0.0, 0.0, bending)


def frequencies(delta, bending, count=3):
    rows = []
    for gamma in GAMMAS:
        state = st.straight_state(BEAM, "cantilever", "proposed", gamma * SCALE, modes=MODES,
                                  body=body(delta, bending=bending))
        rows.append(state.modes.frequency[state.modes.bending_share > 0.5][:count] / SCALE)
    return np.array(rows)


def diagram(path):
    fig, axes = new_figure(1, 2, figsize=(10.0, 4.6), sharey=True)
    table = {}
    for ax, bending in zip(axes, ("flapwise", "chordwise")):
        for delta, color in zip(DELTAS, ("k", "tab:blue", "tab:orange", "tab:red")):
            values = frequencies(delta, bending)
            table[bending, delta] = values
            for mode in range(values.shape[1]):
                ax.plot(GAMMAS, values[:, mode], color=color, lw=1.4,
                        label=f"delta = {delta:g}" if mode == 0 else None)
        ax.plot(GAMMAS, GAMMAS, color="0.5", ls=":", lw=1, label="1 x spin speed")
        ax.set_title(f"{bending}: proposed, cantilever, modes {MODES}", fontsize=10)
        ax.set_xlabel("gamma = Omega sqrt(rho L^4 / EI)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("bending frequency / sqrt(EI / rho L^4) (spinning frame)")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=110)
    return table


def print_frequency_table(table):
    print("\nFirst bending frequency / sqrt(EI / rho L^4) at gamma = 4, 8, 12\n")
    print("| bending | delta | gamma 4 | gamma 8 | gamma 12 |")
    print("|---|---|---|---|---|")
    picks = [int(np.argmin(np.abs(GAMMAS - g))) for g in (4.0, 8.0, 12.0)]
    for (bending, delta), values in table.items():
        print(f"| {bending} | {delta:g} | " + " | ".join(f"{values[i, 0]:.4f}" for i in picks)
              + " |")


def critical_speed_tables():
    print("\nLinear cantilever, chordwise: critical speed / omega_1 (bare beam) against the tip "
          "mass ratio mu and delta\n")
    omega_1 = first_bending_frequency(BEAM, "cantilever")
    print("| mu | delta 0 | delta 1 | delta 2 |")
    print("|---|---|---|---|")
    for mu in (0.0, 0.25, 0.5, 1.0):
        cells = [st.critical_speed(BEAM, "cantilever", "linear", 2.0 * omega_1, modes=(2, 8, 2, 8),
                                   body=body(delta, mu))[0] / omega_1 for delta in (0.0, 1.0, 2.0)]
        print(f"| {mu:g} | " + " | ".join(f"{c:.4f}" for c in cells) + " |")
    pinned = sb.Beam(L=20.0, **PAPER_MATERIAL)
    omega_1 = first_bending_frequency(pinned, "pinned")
    print("\nPinned beam held at both ends (L = 20 m), proposed (2, 3, 3, 3): buckling speed of "
          "the straight state against delta\n")
    print("| delta | buckling speed (rad/s) | / omega_1 |")
    print("|---|---|---|")
    for delta in (0.0, 0.25, 0.5, 1.0, 2.0):
        speed, _ = st.critical_speed(pinned, "pinned", "proposed", 2.0 * omega_1,
                                     body=body(delta))
        print(f"| {delta:g} | {speed:.5g} | {speed / omega_1:.4f} |")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", default="docs", help="folder of the PNG")
    args = parser.parse_args(argv)
    folder = pathlib.Path(args.docs)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "campbell-hub.png"
    table = diagram(path)
    print(f"-> {path}")
    print_frequency_table(table)
    critical_speed_tables()


if __name__ == "__main__":
    main()
