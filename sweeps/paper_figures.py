"""The seed paper's Figs. 3 and 5 (all four formulations on one plot each) and the convergence
of the peak deflection with modes, printed as a Markdown table.

    python sweeps/paper_figures.py            # writes docs/fig3_cantilever.png, docs/fig5_pinned.png
"""
import argparse
import pathlib

import sweepbeam as sb
from sweepbeam.plots import plot_histories

SEQUENCES = {
    1: [(2, 3, 2, 3), (3, 4, 3, 4), (4, 5, 4, 5), (6, 7, 6, 7), (8, 8, 8, 8)],
    2: [(2, 3, 3, 3), (3, 4, 4, 4), (4, 5, 5, 5), (6, 7, 7, 7), (8, 8, 9, 8)],
}
TITLES = {
    1: "Fig. 3: free-end deflection, cantilever L = 10 m, modes (2, 3, 2, 3)",
    2: "Fig. 5: midpoint deflection, pinned-pinned L = 20 m, modes (2, 3, 3, 3)",
}
FILES = {1: "fig3_cantilever.png", 2: "fig5_pinned.png"}


def figures(folder):
    for example in (1, 2):
        scene = sb.paper_example(example)
        runs = [sb.simulate(scene, formulation=f) for f in sb.FORMULATIONS]
        path = plot_histories(runs, folder / FILES[example], title=TITLES[example])
        for ds in runs:
            outcome = (f"min u2 = {float(ds.u2_probe.min()):+.4f} m" if ds.attrs["status"] == "ok"
                       else f"diverged at t = {ds.attrs['t_diverged']:.2f} s")
            print(f"example {example}  {ds.attrs['formulation']:9s} {outcome}")
        print(f"  -> {path}")


def convergence_table():
    print("\n| example | modes (mu1, mu2, nu1, nu2) | proposed min u2 (m) | naive min u2 (m) |")
    print("|---|---|---|---|")
    for example, sequence in SEQUENCES.items():
        scene = sb.paper_example(example)
        for modes in sequence:
            peaks = [float(sb.simulate(scene, formulation=f, modes=modes, integrator="newmark")
                           .u2_probe.min()) for f in ("proposed", "naive")]
            print(f"| {example} | {modes} | {peaks[0]:.5f} | {peaks[1]:.5f} |")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--folder", default=pathlib.Path(__file__).resolve().parents[1] / "docs",
                        type=pathlib.Path, help="where the PNGs go")
    args = parser.parse_args(argv)
    args.folder.mkdir(parents=True, exist_ok=True)
    figures(args.folder)
    convergence_table()


if __name__ == "__main__":
    main()
