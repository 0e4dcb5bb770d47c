#!/usr/bin/env python3
"""Campaign throughput and memory (docs/campaign.md, "Throughput and memory"; scripts/campaign_bench.sh).

Measures, with the bioquad_campaign executable given:
- throughput in drone-steps per second (a drone-step is one control sample of one flight, integration
  included: the rows' `samples` column summed, over the process's wall time, start-up and output included)
  with --threads 2, for (a) a plain campaign: the disturbed helix at 1 kHz with bb-fbsmc, rk4, no noise, no
  motor lag, and (b) a slice of the committed robustness campaign (every pair, noise, gusts, motor lag,
  the literal BSMC pairs at 5 kHz); the median of REPS runs;
- peak resident memory (ru_maxrss of the process) for 100 and 10,000 flights of the same short flight:
  memory must not grow with the number of flights;
- optionally (--perf) where the time goes: `perf record` of one plain run, the top symbols by self time;
- optionally (--callgrind) instructions per drone-step, which the machine's load does not change, of a
  short plain campaign and of a robustness slice (one thread, under valgrind's callgrind), split into the
  campaign runner (everything but the flights: files, sampling, each flight's scenario and validation,
  rows), the sensor noise, the plant's integration, the rest of the flight (controller, reference,
  metrics, limits) and, across all of them, the C library's math (libm).
Writes a JSON file and a Markdown block, and splices the block into a document between
<!-- campaign-bench:begin --> and <!-- campaign-bench:end --> if --doc is given.
"""
import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BEGIN, END = "<!-- campaign-bench:begin -->", "<!-- campaign-bench:end -->"

PLAIN = """schema_version = 1
name = "throughput"
scenario = "disturbed"
flights = {flights}
seed = 1
duration_s = {duration}
control_rate_hz = 1000
integrator = "rk4"
controllers = ["bb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.2
max = 0.2
apply = "relative"
"""


def fly(exe, spec, out, args=()):
    """Runs one campaign; returns (wall s, drone-steps, rows, peak RSS KiB, CPU s: user + system)."""
    if out.exists():
        out.unlink()
    start = time.monotonic()
    proc = subprocess.Popen([str(exe), str(spec), "--out", str(out), "--quiet", *args])
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - start
    if status != 0:
        sys.exit(f"campaign_bench.py: error: {exe} {spec} exited with status {status}")
    steps = rows = 0
    with open(out) as f:
        header = None
        for line in f:
            if line.startswith("#"):
                continue
            fields = line.split(",")
            if header is None:
                header = fields
                col = header.index("samples")
                continue
            steps += int(fields[col])
            rows += 1
    return wall, steps, rows, usage.ru_maxrss, usage.ru_utime + usage.ru_stime


def throughput(exe, spec, out, reps, args):
    runs = [fly(exe, spec, out, args) for _ in range(reps)]
    rates = sorted(r[1] / r[0] for r in runs)
    cpu = sorted(r[4] / r[1] for r in runs)  # CPU seconds per drone-step
    wall, steps, rows, _, _ = runs[0]
    return {"rows": rows, "drone_steps": steps, "reps": reps, "wall_s": [r[0] for r in runs],
            "drone_steps_per_s_median": statistics.median(rates), "drone_steps_per_s_all": rates,
            "cpu_ns_per_drone_step_median": statistics.median(cpu) * 1e9}


def perf_top(exe, spec, out, tmp, n=12):
    if shutil.which("perf") is None:
        return None
    data = tmp / "perf.data"
    if out.exists():
        out.unlink()
    rec = subprocess.run(["perf", "record", "-q", "-F", "2000", "-g", "-o", str(data), str(exe), str(spec), "--out",
                          str(out), "--quiet", "--threads", "2"], capture_output=True, text=True)
    if rec.returncode != 0:
        return {"error": rec.stderr.strip().splitlines()[-1] if rec.stderr.strip() else f"status {rec.returncode}"}
    rep = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--stdio", "--sort", "dso,symbol",
                          "-g", "none", "--percent-limit", "0.8"], capture_output=True, text=True)
    top = []
    for line in rep.stdout.splitlines():
        m = re.match(r"\s+([\d.]+)%\s+(\S+)\s+\[\.\]\s+(.*)", line)
        if m:
            symbol = re.sub(r"(\s+-)+\s*$", "", m.group(3)).strip()
            top.append({"percent": float(m.group(1)), "dso": m.group(2), "symbol": symbol[:110]})
    return {"top": top[:n]}


CALLGRIND_PARTS = [  # (key, demangled function whose inclusive cost it is)
    ("flight", "bioquad::sim::Simulator::run("),
    ("noise", "bioquad::sim::Simulator::Impl::measure("),
    ("integration", "bioquad::sim::Simulator::Impl::integrate_period("),
]


def callgrind(exe, spec, out, tmp, args):
    """Instructions per drone-step of one single-threaded run, by part (CALLGRIND_PARTS), or None."""
    if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
        return None
    data = tmp / "callgrind.out"
    if out.exists():
        out.unlink()
    rec = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={data}", str(exe), str(spec), "--out",
                          str(out), "--quiet", "--threads", "1", *args], capture_output=True, text=True)
    if rec.returncode != 0:
        return {"error": rec.stderr.strip().splitlines()[-1] if rec.stderr.strip() else f"status {rec.returncode}"}
    steps = sum(int(row["samples"]) for row in read_rows(out))

    def costs(inclusive):
        rep = subprocess.run(["callgrind_annotate", f"--inclusive={inclusive}", "--threshold=100", str(data)],
                             capture_output=True, text=True).stdout
        for line in rep.splitlines():
            m = re.match(r"\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(.*)", line)
            if m:
                yield int(m.group(1).replace(",", "")), m.group(2)

    total, parts, libm = 0, {}, 0
    for ir, name in costs("yes"):
        if "PROGRAM TOTALS" in name:
            total = ir
        for key, function in CALLGRIND_PARTS:
            if function in name and key not in parts:
                parts[key] = ir
    for ir, name in costs("no"):
        if "libm.so" in name:
            libm += ir
    flight = parts.get("flight", 0)
    per = {"total": total, "runner": total - flight, "noise": parts.get("noise", 0),
           "integration": parts.get("integration", 0), "libm": libm}
    per["rest_of_flight"] = flight - per["noise"] - per["integration"]
    return {"drone_steps": steps, "per_drone_step": {k: v / steps for k, v in per.items()}}


def read_rows(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].rstrip("\n").split(",")
    col = header.index("samples")
    return [{"samples": line.split(",")[col]} for line in lines[1:]]


def markdown(r):
    a, b = r["plain"], r["robustness"]
    lines = [
        f"Measured by `scripts/campaign_bench.sh` at commit {r['commit']} on {r['machine']} "
        f"({r['date']}, load average before: {r['load_before']}), `--threads 2`, median of {a['reps']} runs; "
        "the machine is shared, so these are lower bounds of what it does when quiet.",
        "",
        "| campaign | rows | drone-steps per run | drone-steps/s (median) | CPU time per drone-step (median) | "
        "2 cores' worth at that cost | target |",
        "|---|---|---|---|---|---|---|",
        f"| plain: `disturbed` helix, `bb-fbsmc`, 1 kHz, rk4, {a['duration_s']:g} s flights | {a['rows']:,} | "
        f"{a['drone_steps']:,} | {a['drone_steps_per_s_median'] / 1e6:.2f} M | {a['cpu_ns_per_drone_step_median']:.0f} ns | "
        f"{2e3 / a['cpu_ns_per_drone_step_median']:.2f} M/s | 5 M: "
        f"{'met' if a['drone_steps_per_s_median'] >= 5e6 else 'not met'} |",
        f"| robustness slice (shard {b['shard']}: every pair, noise, gust, motor lag, BSMC at 5 kHz) | {b['rows']:,} | "
        f"{b['drone_steps']:,} | {b['drone_steps_per_s_median'] / 1e6:.2f} M | {b['cpu_ns_per_drone_step_median']:.0f} ns | "
        f"{2e3 / b['cpu_ns_per_drone_step_median']:.2f} M/s | 5 M: "
        f"{'met' if b['drone_steps_per_s_median'] >= 5e6 else 'not met'} |",
        "",
        "\"2 cores' worth\" is 2 / (CPU time per drone-step): what both cores would fly if the campaign had "
        "them to itself at the cost measured; the wall-clock figure is what it got on the shared machine.",
        "",
        "| flights (0.1 s each, `bb-fbsmc`, 1 kHz) | rows | peak resident memory |",
        "|---|---|---|",
    ]
    for m in r["memory"]:
        lines.append(f"| {m['flights']:,} | {m['rows']:,} | {m['peak_rss_kib'] / 1024:.1f} MiB |")
    flat = r["memory"][-1]["peak_rss_kib"] / r["memory"][0]["peak_rss_kib"]
    lines += ["", f"Memory for 10,000 flights is {flat:.2f}x that for 100 (flat: rows are streamed)."]
    if r.get("perf") and r["perf"].get("top"):
        lines += ["", "Where the time of the plain campaign goes (`perf record`, self time, symbols above 0.8 %):", "",
                  "| self | object | symbol |", "|---|---|---|"]
        for t in r["perf"]["top"]:
            lines.append(f"| {t['percent']:.1f} % | `{t['dso']}` | `{t['symbol']}` |")
    cg = r.get("callgrind")
    if cg and all(isinstance(cg.get(k), dict) and "per_drone_step" in cg[k] for k in ("plain", "robustness")):
        p, q = cg["plain"]["per_drone_step"], cg["robustness"]["per_drone_step"]
        lines += ["", "Instructions per drone-step (valgrind's callgrind, one thread: the load does not change them), "
                  f"plain: {cg['plain']['flights']} flights of {cg['plain']['duration_s']:g} s, robustness: "
                  f"shard {cg['robustness']['shard']} ({cg['robustness']['drone_steps']:,} drone-steps):", "",
                  "| part | plain | robustness slice |", "|---|---|---|"]
        for key, text in (("total", "total"),
                          ("runner", "campaign runner and process: start-up, files, sampling, each flight's scenario and "
                           "validation, rows"),
                          ("noise", "sensor noise (Box-Muller on MT19937-64, 12 numbers per sample)"),
                          ("integration", "integration of the plant (rk4: 4 right-hand sides per sample)"),
                          ("rest_of_flight", "rest of the flight: controller, reference, metrics, limits"),
                          ("libm", "of all these, in the C library's math (libm)")):
            lines.append(f"| {text} | {p[key]:,.0f} | {q[key]:,.0f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaign", required=True, help="the bioquad_campaign executable")
    ap.add_argument("--robustness", required=True, help="examples/campaigns/robustness.toml")
    ap.add_argument("--shard", default="1/100", help="the robustness slice")
    ap.add_argument("--flights", type=int, default=400, help="flights of the plain campaign")
    ap.add_argument("--duration", type=float, default=10, help="their duration [s]")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--perf", action="store_true")
    ap.add_argument("--callgrind", action="store_true", help="instructions per drone-step (about 2 min)")
    ap.add_argument("--callgrind-shard", default="1/1000", help="the robustness slice under callgrind")
    ap.add_argument("--json", required=True)
    ap.add_argument("--doc")
    ap.add_argument("--commit", default="unknown")
    a = ap.parse_args()
    exe = Path(a.campaign).resolve()
    tmp = Path(tempfile.mkdtemp(prefix="campaign_bench."))
    try:
        r = {"commit": a.commit, "machine": f"{platform.node()} ({os.cpu_count()} cores, {platform.processor() or platform.machine()})",
             "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
             "load_before": " ".join(f"{x:.2f}" for x in os.getloadavg())}
        plain = tmp / "plain.toml"
        plain.write_text(PLAIN.format(flights=a.flights, duration=a.duration))
        r["plain"] = throughput(exe, plain, tmp / "plain.csv", a.reps, ["--threads", "2"])
        r["plain"]["duration_s"] = a.duration
        r["robustness"] = throughput(exe, Path(a.robustness).resolve(), tmp / "rob.csv", a.reps,
                                     ["--threads", "2", "--shard", a.shard])
        r["robustness"]["shard"] = a.shard
        r["memory"] = []
        for flights in (100, 10000):
            spec = tmp / f"mem{flights}.toml"
            spec.write_text(PLAIN.format(flights=flights, duration=0.1))
            wall, steps, rows, rss, _ = fly(exe, spec, tmp / "mem.csv", ["--threads", "2"])
            r["memory"].append({"flights": flights, "rows": rows, "wall_s": wall, "peak_rss_kib": rss})
        if a.perf:
            r["perf"] = perf_top(exe, plain, tmp / "perf.csv", tmp)
        if a.callgrind:
            short = tmp / "callgrind_plain.toml"
            short.write_text(PLAIN.format(flights=4, duration=a.duration))
            cp = callgrind(exe, short, tmp / "cg_plain.csv", tmp, [])
            cr = callgrind(exe, Path(a.robustness).resolve(), tmp / "cg_rob.csv", tmp, ["--shard", a.callgrind_shard])
            if cp and cr:
                cp.update({"flights": 4, "duration_s": a.duration})
                cr["shard"] = a.callgrind_shard
                r["callgrind"] = {"plain": cp, "robustness": cr}
        r["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    Path(a.json).write_text(json.dumps(r, indent=1) + "\n")
    block = markdown(r)
    print(block)
    if a.doc:
        doc = Path(a.doc).read_text()
        if BEGIN not in doc or END not in doc:
            sys.exit(f"campaign_bench.py: error: {a.doc} has no {BEGIN} ... {END} block")
        doc = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: f"{BEGIN}\n{block}\n{END}", doc, flags=re.S)
        Path(a.doc).write_text(doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
