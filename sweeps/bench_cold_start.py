"""A user's first call with a cold Numba cache: ``sweepbeam.simulate(sweepbeam.paper_example(1))``
in a fresh process with an empty ``NUMBA_CACHE_DIR``, so that every kernel it runs compiles.

Reports the import and the call, wall time and the process's CPU time (the CPU time is the
steadier figure on a machine that other work shares: the wall time of a compilation stretches
with the load, its CPU time much less), and the load average at the start.

    python sweeps/bench_cold_start.py             # three fresh processes, ~1 min idle
    python sweeps/bench_cold_start.py --runs 1
    python sweeps/bench_cold_start.py --write-docs  # and its section of docs/benchmarks.md
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import _harness as harness

CHILD = """
import json, time, warnings
t0, c0 = time.perf_counter(), time.process_time()
import sweepbeam as sb
t1, c1 = time.perf_counter(), time.process_time()
warnings.simplefilter("ignore")
ds = sb.simulate(sb.paper_example(1))
t2, c2 = time.perf_counter(), time.process_time()
print(json.dumps(dict(import_wall=t1 - t0, import_cpu=c1 - c0, call_wall=t2 - t1,
                      call_cpu=c2 - c1, model=ds.attrs.get("model", ""))))
"""


def cold_call():
    """The figures of one fresh process with an empty Numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        done = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True,
                              text=True, check=True)
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["notices"] = [line for line in done.stderr.splitlines()
                          if line.startswith("sweepbeam: compiling")]
    return figures


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="fresh processes (default 3)")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("cold_start", "A user's first call with an empty Numba cache",
                            script=__file__, argv=argv)
    report.line("`sweepbeam.simulate(sweepbeam.paper_example(1))` in a fresh process with an "
                "empty NUMBA_CACHE_DIR (issue 23's target: within 20 s).")
    table = report.table(["load", "import wall (s)", "import CPU (s)", "first simulate wall (s)",
                          "first simulate CPU (s)", "model"])
    notices = set()
    for _ in range(args.runs):
        load = os.getloadavg()[0]
        r = cold_call()
        table.row(f"{load:.1f}", f"{r['import_wall']:.1f}", f"{r['import_cpu']:.1f}",
                  f"{r['call_wall']:.1f}", f"{r['call_cpu']:.1f}", r["model"])
        notices.update(r["notices"])
    for line in sorted(notices):
        report.line(f"It said: `{line}`")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
