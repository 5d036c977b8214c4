"""Run the IOOS compliance checker (CF 1.8) on every kind of file sweepbeam writes.

    pip install -e '.[cf]'
    python sweeps/cf_check.py [--out FOLDER]

Writes a ``simulate`` file, a sweep file with histories and that sweep classified, runs
``compliance-checker --test cf:1.8`` on each and prints its error (high priority) and warning
(medium priority) counts with their messages.  Exit status 1 if any file has an error or a
warning.  The checker's own crashes (a check that cannot handle a string coordinate such as
``formulation``) are printed as such: they are the checker's limits, not findings about the file.
tests/test_schema.py keeps the same rules without the checker.
"""
import argparse
import json
import os
import sys
import tempfile

import sweepbeam as sb
from sweepbeam.netcdf import write_netcdf

SWEEP = dict(support="cantilever", formulations=["linear", "proposed"], t_end=1.0,
             output_interval=0.05, grid=dict(omega_s=[2.0, 12.0], T_s=[0.0, 0.5], L=[10.0]))


def write_examples(folder):
    swept = sb.sweep(SWEEP, progress=False)
    return {
        "simulate": write_netcdf(sb.simulate(sb.paper_example(1, t_end=1.0), "proposed"),
                                 os.path.join(folder, "simulate.nc")),
        "sweep": write_netcdf(swept, os.path.join(folder, "sweep.nc")),
        "classified sweep": write_netcdf(sb.classify(swept, reference="proposed"),
                                         os.path.join(folder, "classified.nc")),
    }


def check(path, test="cf:1.8"):
    """(errors, warnings, checker crashes) of one file, each a list of messages."""
    from compliance_checker.runner import CheckSuite, ComplianceChecker

    suite = CheckSuite()
    suite.load_all_available_checkers()
    report = path + ".cf.json"
    ComplianceChecker.run_checker(path, [test], 0, "normal", output_filename=report,
                                  output_format="json")
    with open(report) as f:
        result = json.load(f)[test]
    os.remove(report)
    found = [[f"{item['name']}: {msg}" for item in result[key] for msg in item["msgs"]]
             for key in ("high_priorities", "medium_priorities")]
    _, crashes = suite.run_all(suite.load_dataset(path), [test], skip_checks=[])[test]
    return found[0], found[1], [f"{name}: {err[0]}" for name, err in crashes.items()]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="folder for the files (default: a temporary one)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.out or scratch
        os.makedirs(folder, exist_ok=True)
        failed = False
        for kind, path in write_examples(folder).items():
            errors, warnings, crashes = check(path)
            failed |= bool(errors or warnings)
            print(f"{kind:17s} {os.path.basename(path):15s} errors {len(errors)}  "
                  f"warnings {len(warnings)}  checker crashes {len(crashes)}")
            for label, messages in (("error", errors), ("warning", warnings),
                                    ("checker crash", crashes)):
                for message in messages:
                    print(f"    {label}: {message}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
