"""Campbell diagrams, critical speeds side by side, and the measured RK4 step limit.

    python sweeps/stability_campbell.py      # PNGs into docs/, tables printed as Markdown
"""
import argparse
import math
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import step_limit

DIAGRAMS = [("proposed", "cantilever"), ("linear", "cantilever"), ("proposed", "pinned"),
            ("hdv", "pinned")]
LENGTHS = {"cantilever": (5.0, 10.0, 15.0, 20.0), "pinned": (10.0, 15.0, 20.0, 30.0)}


def campbell_diagrams(folder):
    for formulation, support in DIAGRAMS:
        path = folder / f"campbell-{support}-{formulation}.png"
        ds = sb.campbell(formulation, support, path=path)
        print(f"{formulation:9s} {support:10s} critical speed {ds.attrs['critical_speed']:.4g} rad/s "
              f"({ds.attrs['critical_instability']}) -> {path}")


def critical_speed_tables():
    for support in ("cantilever", "pinned"):
        table = sb.critical_speeds(support, lengths=LENGTHS[support])
        print(f"\n{support}: critical speed of the straight state (rad/s); '-' = stable up to "
              f"{table.attrs['search_up_to']:g} omega_1\n")
        print("| L (m) | omega_1 at rest | " + " | ".join(table.formulation.values) + " |")
        print("|---" * (2 + table.formulation.size) + "|")
        for length in table.L.values:
            row = table.critical_speed.sel(L=length).values
            cells = ["-" if np.isnan(v) else f"{v:.4g}" for v in row]
            print(f"| {length:g} | {float(table.omega_1.sel(L=length)):.4g} | " + " | ".join(cells) + " |")


def step_limits():
    rk4, omega_max = step_limit()
    newmark, _ = step_limit(integrator="newmark", high=50.0, steps=5000)
    print(f"\nRK4 diverges from dt * omega_max = {rk4:.4f} on (2 sqrt 2 = {2 * math.sqrt(2):.4f}; "
          f"negative real axis 2.785); omega_max = {omega_max:.1f} rad/s (cantilever, L = 10 m)")
    print("Newmark: no divergence up to dt * omega_max = 50" if math.isnan(newmark)
          else f"Newmark diverges from {newmark:.3f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", default="docs", help="folder of the PNGs")
    args = parser.parse_args(argv)
    folder = pathlib.Path(args.docs)
    folder.mkdir(parents=True, exist_ok=True)
    campbell_diagrams(folder)
    critical_speed_tables()
    step_limits()


if __name__ == "__main__":
    main()
