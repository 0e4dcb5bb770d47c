#!/usr/bin/env python3
"""Benchmarks of the Python package (scripts/bench.sh; docs/benchmarks.md, "Python"):

* ``bioquad.simulate`` of the 100 s disturbed flight against the ``bioquad_sim`` process without CSV
  (``--quiet``, no ``--out``), at the default 10 kHz (bb-bsmc) and at 1 kHz (bb-fbsmc): runs interleaved,
  median of ``--reps`` each. The process time includes its start-up (a few ms).
* ``Controller.update`` called from Python (pre-built reference and state objects, the output object
  included): median over ``--reps`` batches of ``--calls`` calls.

Run with the Python that has the package (PYTHONPATH=<build>/python for the build tree's).
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

import bioquad


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def time_process(argv):
    """(wall, CPU) seconds of one bioquad_sim process."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    assert proc.returncode == 0, proc.returncode
    return wall, usage.ru_utime + usage.ru_stime


def time_simulate(**kwargs):
    """(wall, CPU) seconds of one simulate() call."""
    start, cpu = time.perf_counter(), cpu_self()
    result = bioquad.simulate("disturbed", **kwargs)
    elapsed, used = time.perf_counter() - start, cpu_self() - cpu
    assert result.status == "complete", result.fault
    return elapsed, used


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True, help="bioquad_sim")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--calls", type=int, default=200000)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    flights = {"10kHz_bb-bsmc": {}, "1kHz_bb-fbsmc": {"controller": "bb-fbsmc", "rate": 1000}}
    out = {"bioquad_file": os.path.relpath(bioquad.__file__, os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "python": sys.version.split()[0], "reps": args.reps, "simulate": {}}
    for name, kw in flights.items():
        flags = []
        for key, flag in (("controller", "--controller"), ("rate", "--rate")):
            if key in kw:
                flags += [flag, str(kw[key])]
        cli, py = [], []
        for _ in range(args.reps):
            cli.append(time_process([args.sim, "--scenario", "disturbed", "--quiet", *flags]))
            py.append(time_simulate(**kw))
        med = {f"{who}_median_{what}": statistics.median(x[i] for x in runs)
               for who, runs in (("cli", cli), ("python", py)) for i, what in enumerate(("s", "cpu_s"))}
        out["simulate"][name] = {"cli_s": cli, "python_s": py, **med,
                                 "ratio": med["python_median_s"] / med["cli_median_s"],
                                 "cpu_ratio": med["python_median_cpu_s"] / med["cli_median_cpu_s"]}
        print(f"{name}: CLI {med['cli_median_s']:.3f} s ({med['cli_median_cpu_s']:.3f} CPU), simulate "
              f"{med['python_median_s']:.3f} s ({med['python_median_cpu_s']:.3f} CPU)", file=sys.stderr)

    preset = bioquad.preset("firmware")
    ref, state = bioquad.ReferenceSample([0, 8, -8], [0.8, 0, 0.2]), bioquad.PlantState([0, 0, -8])
    per_call = {}
    for kind in ("bb-bsmc", "bb-fbsmc"):
        c = bioquad.Controller(kind, preset.controller)
        update, dt = c.update, 1e-3
        batches = []
        for _ in range(args.reps):
            c.reset()
            start = time.perf_counter()
            for _ in range(args.calls):
                update(ref, state, dt)
            batches.append((time.perf_counter() - start) / args.calls * 1e9)
        per_call[kind] = {"ns_batches": batches, "ns_median": statistics.median(batches)}
        print(f"Controller.update {kind}: {statistics.median(batches):.0f} ns per call", file=sys.stderr)
    out["controller_update"] = per_call
    out["calls"] = args.calls
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
