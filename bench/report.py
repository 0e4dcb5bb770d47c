#!/usr/bin/env python3
"""The benchmark report of issue 6 (driven by scripts/bench.sh).

  report.py processes --sim BIOQUAD_SIM --long SECONDS --out FILE.json
      runs bioquad_sim as a process (wall time and peak resident memory from wait4)
  report.py report --raw DIR --build DIR --root DIR --md FILE.md --json FILE.json [...]
      reads every raw result in DIR and writes the report: docs/benchmarks.md and docs/benchmarks.json
"""
import argparse
import datetime
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

MIB = 1024 * 1024


# ----------------------------------------------------------------------------------------------------
# processes: wall time and peak memory of bioquad_sim runs
# ----------------------------------------------------------------------------------------------------
def run_process(rss_tool, argv):
    """Wall time and peak RSS through bioquad_bench_rss (see bench/rss.cpp for why not from Python)."""
    p = subprocess.run([rss_tool] + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall, rss, code = p.stdout.split()
    tmp = tempfile.gettempdir()
    return {"argv": [a.replace(tmp, "$TMP") for a in argv[1:]], "exit": int(code), "wall_s": float(wall), "max_rss_kib": int(rss),
            "stderr": p.stderr.strip()[-300:]}


def processes(args):
    tmp = tempfile.mkdtemp(prefix="bioquad_bench_")
    csv = os.path.join(tmp, "run.csv")
    summary = os.path.join(tmp, "run.json")
    base = [args.sim, "--scenario", "disturbed", "--quiet"]
    cases = [
        ("1khz_100s_no_csv", ["--rate", "1000", "--controller", "bb-fbsmc"]),
        ("1khz_100s_rk4_no_csv", ["--rate", "1000", "--controller", "bb-fbsmc", "--integrator", "rk4"]),
        ("1khz_100s_csv_100hz", ["--rate", "1000", "--controller", "bb-fbsmc", "--out", csv, "--summary", summary]),
        ("1khz_100s_csv_full", ["--rate", "1000", "--log-rate", "1000", "--controller", "bb-fbsmc", "--out", csv]),
        ("1khz_long_csv_100hz", ["--rate", "1000", "--controller", "bb-fbsmc", "--duration", str(args.long),
                                 "--out", csv, "--summary", summary]),
        ("10khz_100s_no_csv", []),
        ("10khz_100s_csv_100hz", ["--out", csv, "--summary", summary]),
    ]
    out = {"long_duration_s": args.long, "runs": {}}
    for name, extra in cases:
        best = None
        walls = []
        # The rk4 flight is short (tens of ms), so its figure is the median of more runs; the others the best of 2.
        for _ in range(1 if "long" in name else 9 if "rk4" in name else 2):
            r = run_process(args.rss, base + extra)
            r["csv_bytes"] = os.path.getsize(csv) if os.path.exists(csv) and "--out" in extra else 0
            walls.append(r["wall_s"])
            if best is None or r["wall_s"] < best["wall_s"]:
                best = r
            for f in (csv, summary):
                if os.path.exists(f):
                    os.unlink(f)
        if "rk4" in name:
            best["wall_s"] = statistics.median(walls)
            best["wall_s_all"] = walls
        out["runs"][name] = best
        print(f"bench: {name}: {best['wall_s']:.3f} s, {best['max_rss_kib'] / 1024:.1f} MiB, exit {best['exit']}",
              file=sys.stderr)
    os.rmdir(tmp)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)


# ----------------------------------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------------------------------
def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, timeout=30).stdout.strip()
    except Exception:
        return ""


def machine(root):
    cpu = ""
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    mem = ""
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal"):
                mem = f"{int(line.split()[1]) / 1024 / 1024:.1f} GiB"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory": mem,
        "os": sh(". /etc/os-release && echo $PRETTY_NAME"),
        "kernel": platform.release(),
        "compiler": sh("c++ --version | head -1"),
        "sundials": sh("dpkg-query -W -f='${Version}' libsundials-dev 2>/dev/null"),
        "google_benchmark": sh("dpkg-query -W -f='${Version}' libbenchmark-dev 2>/dev/null"),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "git_commit": sh(f"git -C '{root}' rev-parse --short HEAD"),
        "git_dirty": bool(sh(f"git -C '{root}' status --porcelain --untracked-files=no")),
        "load_average": open("/proc/loadavg").read().split()[:3],
    }


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def gbench_index(doc, statistic):
    """name -> benchmark entry for the given aggregate ('median', 'min') or the plain iteration."""
    out = {}
    if not doc:
        return out
    for b in doc["benchmarks"]:
        name = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == statistic:
                out[name] = b
        elif name not in out and statistic == "single":
            out[name] = b
    if statistic != "single" and not out:  # one repetition: no aggregates
        return gbench_index(doc, "single")
    return out


def ns(b, clock="real_time"):
    t = b[clock]
    unit = b.get("time_unit", "ns")
    return t * {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]


CATEGORIES = [  # (category, regex on the callgrind function line), first match wins
    ("libm", r"libm\.so|/math/|s_sin|s_tan|e_atan2|s_expm1|e_pow|e_exp|s_atan|e_fmod|sincos"),
    ("CVODE (Debian -O0)", r"libsundials"),
    ("N_Vector arithmetic (serial_ops.cpp)",
     r"serial_ops|\(anonymous namespace\)::(linear_sum|scale|wrms_norm|wsqr_sum|abs|inv|add_const|constant|prod|div"
     r"|dot_prod|max_norm|min)\("),
    ("disturbance in the RHS (Disturbance::smooth_at)", r"Disturbance::|smooth_at"),
    ("CSV number formatting (to_chars)", r"to_chars|floating_to_chars|ryu|__to_chars|charconv"),
    ("CSV rows and buffer (csv.cpp, output.cpp)", r"csv\.cpp|output\.cpp|BufferedWriter|write_row|CsvWriter"),
    ("plant derivative + RHS wrapper", r"derivative|plant_rhs|plant\.hpp|rotation\.hpp"),
    ("controller: shunting filters", r"shunting"),
    ("controller: position law", r"position_step|position_update|position_control|acceleration_to_attitude"),
    ("controller: angle + rate laws", r"angle_step|angle_rate_command|rate_step|rate_update|attitude_control"),
    ("controller: mixer", r"mixer|mix<|max_yaw_fraction"),
    ("controller: cascade glue (copies, checks)", r"cascade|Controller<|types\.hpp"),
    # rk4 inlines the plant derivative into its stages ([[gnu::flatten]]): one function, both counted here
    ("Runge-Kutta integrator (runge_kutta.cpp)", r"RungeKutta|runge_kutta"),
    ("simulator loop and metrics", r"metrics|Simulator::Impl::run|integrate_segment|integrate_period|ObserverList"),
    ("libc (memcpy, malloc, ...)", r"libc\.so|/string/|memcpy|memset|malloc|free"),
]


def callgrind_split(path, per):
    """Self instruction counts from callgrind_annotate output, grouped; per = number of steps/evals."""
    if not os.path.exists(path):
        return None
    total = 0
    groups = {}
    functions = []
    for line in open(path, errors="replace"):
        m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)$", line)
        if not m:
            continue
        n = int(m.group(1).replace(",", ""))
        what = m.group(2)
        if "PROGRAM TOTALS" in what:
            total = n
            continue
        cat = "other"
        for name, rx in CATEGORIES:
            if re.search(rx, what):
                cat = name
                break
        groups[cat] = groups.get(cat, 0) + n
        fn = re.sub(r"\(.*", "", what.split(":", 1)[-1]).strip()
        fn = re.sub(r"\s*\[.*\]$", "", fn)
        functions.append((n, fn[-90:]))
    if total == 0:
        return None
    functions.sort(reverse=True)
    return {"total": total, "per": per, "per_unit": total / per,
            "groups": {k: v for k, v in sorted(groups.items(), key=lambda kv: -kv[1])},
            "top_functions": [{"instructions": n, "function": f} for n, f in functions[:12]]}


def fmt_ns(x):
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}"


def met(ok):
    return "**met**" if ok else "**not met**"


def report(args):
    raw = args.raw
    micro_doc = load(os.path.join(raw, "micro.json"))
    sim_doc = load(os.path.join(raw, "sim.json"))
    micro = gbench_index(micro_doc, "median")
    sim = gbench_index(sim_doc, "min")
    procs = load(os.path.join(raw, "processes.json")) or {"runs": {}}
    cv1 = load(os.path.join(raw, "cvode_1khz.json"))
    cv10 = load(os.path.join(raw, "cvode_10khz.json"))
    mach = machine(args.root)
    if micro_doc:
        ctx = micro_doc.get("context", {})
        mach["cpu_mhz_reported"] = ctx.get("mhz_per_cpu")
        mach["caches"] = [f"L{c['level']} {c['type']} {c['size'] // 1024} KiB" for c in ctx.get("caches", [])]
        mach["benchmark_library_build"] = ctx.get("library_build_type")

    R = {"machine": mach, "quick": bool(int(args.quick)), "elapsed_s": args.elapsed_s}

    # ---- micro ----
    pairs = []
    for name, b in micro.items():
        m = re.match(r"cascade_step/(double|float)/(.+)$", name)
        if m:
            pairs.append((m.group(2), m.group(1), ns(b, "cpu_time")))
    order = []
    for p, _, _ in pairs:
        if p not in order:
            order.append(p)
    cascade = {p: {s: t for q, s, t in pairs if q == p} for p in order}
    R["cascade_step_ns"] = cascade
    blocks = {name: ns(b, "cpu_time") for name, b in micro.items() if not name.startswith("cascade_step/")}
    R["building_blocks_ns"] = blocks

    # ---- simulator ----
    sims = {}
    for name, b in sim.items():
        if not name.startswith("simulator/"):
            continue
        key = name.replace("simulator/disturbed_100s/", "").replace("/iterations:1/real_time", "")
        sims[key] = {"wall_s": ns(b) / 1e9, "csv_MB": b.get("csv_MB", 0), "cvode_steps": b.get("cvode_steps"),
                     "rhs_evals": b.get("rhs_evals"), "samples": b.get("samples")}
    R["simulator"] = sims
    fmt = gbench_index(sim_doc, "min").get("csv/format_doubles") or gbench_index(sim_doc, "single").get(
        "csv/format_doubles")
    if fmt:
        R["format_doubles"] = {"MBps": fmt["bytes_per_second"] / 1e6, "ns_per_number": 1e9 / fmt["items_per_second"]}
    R["processes"] = procs
    R["cvode"] = {"1khz": cv1, "10khz": cv10}

    # ---- profiles ----
    prof = {}
    for name, per in [("cascade_double_bb-bsmc", 4096), ("cascade_float_bb-bsmc", 4096),
                      ("cascade_double_cb-smc", 4096), ("derivative_double", 4096)]:
        s = callgrind_split(os.path.join(raw, f"cg_{name}.txt"), per)
        if s:
            prof[name] = s
    for name in ["sim_1khz", "sim_1khz_csv", "sim_1khz_rk4"]:
        samples = None
        s = callgrind_split(os.path.join(raw, f"cg_{name}.txt"), 1)
        if s:
            dur = 2.0 if not R["quick"] else 0.2
            samples = int(round(dur * 1000))
            s["per"] = samples
            s["per_unit"] = s["total"] / samples
            prof[name] = s
    R["profiles"] = prof

    # ---- targets ----
    T = []

    def target(name, figure, unit, limit, ok, note=""):
        T.append({"target": name, "figure": figure, "unit": unit, "limit": limit, "met": ok, "note": note})

    if cascade:
        worst_d = max((v.get("double", 0), p) for p, v in cascade.items())
        worst_f = max((v.get("float", 0), p) for p, v in cascade.items())
        bb = cascade.get("bb-bsmc", {})
        target("full cascade step, double (every pair)", worst_d[0], "ns", "<= 150 ns", worst_d[0] <= 150,
               f"slowest {worst_d[1]}; bb-bsmc {fmt_ns(bb.get('double', float('nan')))} ns; "
               f"fastest {fmt_ns(min(v.get('double', 1e9) for v in cascade.values()))} ns")
        target("full cascade step, float (every pair)", worst_f[0], "ns", "<= 100 ns", worst_f[0] <= 100,
               f"slowest {worst_f[1]}; bb-bsmc {fmt_ns(bb.get('float', float('nan')))} ns; "
               f"fastest {fmt_ns(min(v.get('float', 1e9) for v in cascade.values()))} ns")
    if "plant_derivative/double" in blocks:
        d = blocks["plant_derivative/double"]
        target("plant derivative (double, as the simulator uses it)", d, "ns", "<= 50 ns", d <= 50,
               f"float {fmt_ns(blocks.get('plant_derivative/float', float('nan')))} ns")
    if "1kHz/bb-fbsmc/no_csv" in sims:
        w = sims["1kHz/bb-fbsmc/no_csv"]["wall_s"]
        p = procs["runs"].get("1khz_100s_no_csv", {})
        target("100 s disturbed at 1 kHz, no CSV", w, "s", "<= 0.1 s", w <= 0.1,
               f"Simulator::run, min of repetitions; the whole bioquad_sim process {p.get('wall_s', float('nan')):.3f} s")
    p = procs["runs"].get("1khz_100s_no_csv")
    if p:
        target("100 s disturbed at 1 kHz, CVODE (adams), no CSV: the whole bioquad_sim process", p["wall_s"], "s",
               "<= 0.1 s", p["wall_s"] <= 0.1, "best of 2 runs, start-up included")
    p = procs["runs"].get("1khz_100s_rk4_no_csv")
    if p:
        target("100 s disturbed at 1 kHz, rk4, no CSV: the whole bioquad_sim process", p["wall_s"], "s", "<= 0.03 s",
               p["wall_s"] <= 0.03, f"median of {len(p.get('wall_s_all', [0]))} runs, start-up included")
    if "1kHz/bb-fbsmc/csv_full_rate" in sims:
        w = sims["1kHz/bb-fbsmc/csv_full_rate"]["wall_s"]
        target("100 s disturbed at 1 kHz, full-rate CSV", w, "s", "<= 0.25 s", w <= 0.25,
               f"{sims['1kHz/bb-fbsmc/csv_full_rate']['csv_MB']:.1f} MB of CSV")
    runs = procs["runs"]
    if runs:
        peak = max(r["max_rss_kib"] for r in runs.values()) / 1024
        target("peak memory (max RSS of every bioquad_sim run)", peak, "MiB", "<= 16 MiB", peak <= 16,
               "; ".join(f"{k} {v['max_rss_kib'] / 1024:.1f}" for k, v in runs.items()))
        a, b = runs.get("1khz_100s_csv_100hz"), runs.get("1khz_long_csv_100hz")
        if a and b:
            diff = b["max_rss_kib"] - a["max_rss_kib"]
            same = abs(diff) <= max(256, 0.05 * a["max_rss_kib"])
            target(f"peak memory of a {procs.get('long_duration_s')} s run = that of a 100 s run", b["max_rss_kib"] / 1024,
                   "MiB", "within 5 % (or 256 KiB)", same,
                   f"100 s: {a['max_rss_kib'] / 1024:.2f} MiB, {procs.get('long_duration_s')} s: "
                   f"{b['max_rss_kib'] / 1024:.2f} MiB ({diff:+d} KiB)")
    if "1kHz/bb-fbsmc/csv_full_rate" in sims and "1kHz/bb-fbsmc/no_csv" in sims:
        full, none = sims["1kHz/bb-fbsmc/csv_full_rate"], sims["1kHz/bb-fbsmc/no_csv"]
        extra = full["wall_s"] - none["wall_s"]
        rate = full["csv_MB"] / extra if extra > 0 else float("inf")
        R["csv_MBps_in_simulator"] = rate
        target("CSV output", rate, "MB/s", ">= 50 MB/s", rate >= 50,
               f"full-rate CSV bytes / the time it adds to the 1 kHz run; number formatting alone "
               f"{R.get('format_doubles', {}).get('MBps', float('nan')):.0f} MB/s")
    py = load(os.path.join(raw, "python.json"))
    R["python"] = py
    if py:
        for name, v in py["simulate"].items():
            target(f"bioquad.simulate, 100 s disturbed {name.replace('_', ' ')}, vs bioquad_sim without CSV",
                   100 * (v["ratio"] - 1), "%", "within 5 %", v["ratio"] <= 1.05,
                   f"medians of {py['reps']}: simulate {v['python_median_s']:.3f} s, process {v['cli_median_s']:.3f} s")
        for kind, v in py["controller_update"].items():
            target(f"Controller.update from Python ({kind})", v["ns_median"], "ns", "<= 2000 ns", v["ns_median"] <= 2000,
                   f"median of {py['reps']} batches of {py['calls']:,} calls")
    R["targets"] = T

    with open(args.json, "w") as f:
        json.dump(R, f, indent=1, default=str)
    with open(args.md, "w") as f:
        f.write(markdown(R))


def cvode_table(doc):
    if not doc:
        return "(not measured)\n"
    rows = doc["rows"]
    samples = doc["duration_s"] * doc["control_rate_hz"]
    out = ["| method | restart | rtol | wall [s] | steps | RHS evals | RHS / sample | err-test fails | Jacobians "
           "| max position error [m] | at t [s] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        name = "reference" if r["reference"] else ""
        bold = r["method"] == "adams" and r["restart"] == "reinit" and abs(r["rtol"] - 1e-8) < 1e-20 and not r["reference"]
        cells = [r["method"] + (" (reference)" if name else ""), r["restart"], f"{r['rtol']:.0e}", f"{r['wall_s']:.3f}",
                 f"{r['steps']:,}", f"{r['rhs_evals']:,}", f"{r['rhs_evals'] / samples:.2f}", f"{r['err_test_fails']:,}",
                 f"{r['jac_evals']:,}", "0" if name else f"{r['max_position_error_m']:.2g}",
                 "" if name else f"{r['at_t_s']:.2f}"]
        if bold:
            cells = [f"**{c}**" for c in cells]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def find_row(doc, method, restart, rtol):
    if not doc:
        return None
    for r in doc["rows"]:
        if r["method"] == method and r["restart"] == restart and abs(r["rtol"] - rtol) < rtol * 1e-6 and not r["reference"]:
            return r
    return None


def markdown(R):
    m = R["machine"]
    L = []
    w = L.append
    w("# Benchmarks\n")
    w("Generated by `scripts/bench.sh` (sources: `bench/`, `apps/bioquad_cvode_bench.cpp`); do not edit by hand, "
      "re-run the script. Every figure is also in `docs/benchmarks.json`.")
    if R["quick"]:
        w("\n**QUICK=1 run: short runs, figures not representative.**")
    w("\n## Machine\n")
    w("| | |\n|---|---|")
    w(f"| CPU | {m['cpu']} ({m['cores']} cores, {m.get('cpu_mhz_reported', '?')} MHz reported) |")
    if m.get("caches"):
        w(f"| caches | {', '.join(m['caches'])} |")
    w(f"| memory | {m['memory']} |")
    w(f"| OS | {m['os']}, Linux {m['kernel']} |")
    w(f"| compiler | {m['compiler']}, `-O3 -DNDEBUG` (CMake Release) |")
    w(f"| SUNDIALS | Debian {m['sundials']} (built without optimisation, see below) |")
    w(f"| Google Benchmark | Debian {m['google_benchmark']} (library built as {m.get('benchmark_library_build', '?')}) |")
    w(f"| date | {m['date']} |")
    w(f"| commit | {m['git_commit']}{' + uncommitted changes' if m['git_dirty'] else ''} |")
    w(f"| load average at the end | {' '.join(m['load_average'])} (2 cores: anything above ~1 means other work shared the CPU) |")
    w(f"| whole run | {R['elapsed_s']} s |")

    w("\n## Targets\n")
    w("| target | measured | limit | result | detail |\n|---|---|---|---|---|")
    for t in R["targets"]:
        fig = t["figure"]
        figs = f"{fig:.3f} {t['unit']}" if t["unit"] == "s" else (f"{fig:.1f} {t['unit']}" if fig < 1000 else f"{fig:.0f} {t['unit']}")
        w(f"| {t['target']} | {figs} | {t['limit']} | {met(t['met'])} | {t['note']} |")
    w("\nMicro-benchmarks: the median of 3 repetitions of the CPU time per call (the thread's own time, which other "
      "work on the machine inflates least). Simulator: the fastest of 3 runs, wall clock. The machine is a shared "
      "2-core VM, so a figure can still be inflated by other work (see the load average); the callgrind "
      "instruction counts below are exact and independent of load.")

    w("\n## Controller: the full cascade step\n")
    w("`bioquad::Controller::update` (position law, angle loop, rate law, mixer), replaying 4096 samples recorded "
      "from a closed-loop flight of the helix (t = 10 s on, past the transient) at the pair's own rate: the paper "
      "preset's 10 kHz for the literal pairs, the firmware preset's 1 kHz for `*-fbsmc` (`bench/flight.hpp`). "
      "Float replays the same inputs rounded to float.\n")
    w("| pair | double [ns] | float [ns] |\n|---|---|---|")
    for p, v in R["cascade_step_ns"].items():
        w(f"| {p} | {fmt_ns(v.get('double', float('nan')))} | {fmt_ns(v.get('float', float('nan')))} |")
    w("\n## Building blocks\n")
    w("| benchmark | [ns] |\n|---|---|")
    for k, v in R["building_blocks_ns"].items():
        w(f"| `{k}` | {fmt_ns(v)} |")
    w("\n`stage/*` are the three parts of a bb-bsmc step on their own; `mixer_mix_saturated` drives the mixer's "
      "saturation policy on every call; `mixer_wrench` is the forward map of Eq. (4) that the plant derivative "
      "calls.")

    w("\n## Simulator\n")
    w("The 100 s `disturbed` scenario through the library as `bioquad_sim` runs it (Simulator + metrics, plus the "
      "CSV writer into a temporary file), integrator defaults (Adams, rtol 1e-8, atol 1e-10, reinit at every "
      "sample). At 1 kHz the pair is `bb-fbsmc` (the literal [P] rate laws diverge at 1 kHz), at the paper "
      "preset's 10 kHz `bb-bsmc`. Fastest of 3 runs.\n")
    w("| rate / pair / output | wall [s] | CSV [MB] | CVODE steps | RHS evals |\n|---|---|---|---|---|")
    for k, v in R["simulator"].items():
        w(f"| {k} | {v['wall_s']:.3f} | {v['csv_MB']:.1f} | {int(v['cvode_steps'] or 0):,} | {int(v['rhs_evals'] or 0):,} |")
    if "format_doubles" in R:
        f = R["format_doubles"]
        w(f"\nNumber formatting alone (`BufferedWriter::put(double)`, shortest round trip with `std::to_chars`, to "
          f"/dev/null): {f['MBps']:.0f} MB/s, {f['ns_per_number']:.0f} ns per number. In the simulator a full-rate "
          f"CSV adds its bytes at {R.get('csv_MBps_in_simulator', float('nan')):.0f} MB/s.")
    w("\n### As processes: wall time and peak memory\n")
    w("`bioquad_sim` started as a process by `bioquad_bench_rss` (`wait4`: wall clock and `ru_maxrss`), faster of "
      "2 runs (1 run for the long one).\n")
    w("| run | wall [s] | max RSS [MiB] | CSV [MB] | exit |\n|---|---|---|---|---|")
    for k, v in R["processes"]["runs"].items():
        w(f"| {k} (`{' '.join(v['argv'][2:])}`) | {v['wall_s']:.3f} | "
          f"{v['max_rss_kib'] / 1024:.2f} | {v.get('csv_bytes', 0) / 1e6:.1f} | {v['exit']} |")
    w("\nMemory does not grow with the run: the CSV streams through a 64 KiB buffer, the metrics are running sums, "
      "and every SUNDIALS object is created once.")

    if R.get("python"):
        py = R["python"]
        w("\n## Python\n")
        w("`bench/python_bench.py` on the package of this build (Python " + py["python"] + "). `bioquad.simulate` "
          "runs the flight through the same library as `bioquad_sim` and collects every CSV column at the log rate "
          "(100 Hz) and the summary; the CLI process (`--quiet`, no `--out`) includes its start-up. Runs "
          "interleaved, median of " + str(py["reps"]) + ".\n")
        w("| flight | bioquad_sim [s] | bioquad.simulate [s] | ratio |\n|---|---|---|---|")
        for name, v in py["simulate"].items():
            w(f"| 100 s disturbed, {name.replace('_', ', ')} | {v['cli_median_s']:.3f} | {v['python_median_s']:.3f} | "
              f"{v['ratio']:.3f} |")
        w("\n`Controller.update(reference, state, dt)` from a Python loop, objects built once, the returned "
          "`ControllerOutput` included (median of " + str(py["reps"]) + " batches of " + f"{py['calls']:,}" + " calls):\n")
        w("| pair | ns per call |\n|---|---|")
        for kind, v in py["controller_update"].items():
            w(f"| {kind} | {v['ns_median']:.0f} |")

    w("\n## CVODE configuration\n")
    w("`bioquad_cvode_bench`: each configuration against a reference run (Adams, rtol 1e-12, atol 1e-14, reinit); "
      "error = the largest |p - p_ref| over every control sample; atol = rtol / 100. Restart strategies "
      "(`bioquad::sim::Restart`): `reinit` = CVodeReInit at every sample, CVODE estimates its first step; "
      "`reinit_last_step` = CVodeReInit with the previous segment's last step as the first step; `keep_history` = "
      "no restart, the Adams history runs across the rotor-speed jump. BDF uses a dense difference-quotient "
      "Jacobian, Adams fixed-point iteration. Bold: the default.\n")
    for key, title in [("1khz", "1 kHz, bb-fbsmc"), ("10khz", "10 kHz (the paper preset), bb-bsmc")]:
        doc = R["cvode"][key]
        if doc:
            w(f"### {title}, {doc['duration_s']:g} s\n")
        w(cvode_table(doc))
    w(cvode_choice(R))

    w("\n## Where the time goes (callgrind)\n")
    if not R["profiles"]:
        w("valgrind was not available: no instruction profiles.")
    for name, p in R["profiles"].items():
        unit = "step" if name.startswith("cascade") else ("evaluation" if name.startswith("derivative") else "control sample")
        w(f"\n### `{name}`: {p['per_unit']:,.0f} instructions per {unit}\n")
        w(f"| part | instructions per {unit} | share |\n|---|---|---|")
        for g, n in p["groups"].items():
            w(f"| {g} | {n / p['per']:,.0f} | {100 * n / p['total']:.1f} % |")
    w(why_not(R))
    w(OPTIMISATIONS)
    return "\n".join(L) + "\n"


def cvode_choice(R):
    c1, c10 = R["cvode"]["1khz"], R["cvode"]["10khz"]
    d1, d10 = find_row(c1, "adams", "reinit", 1e-8), find_row(c10, "adams", "reinit", 1e-8)
    l1, l10 = find_row(c1, "adams", "reinit_last_step", 1e-8), find_row(c10, "adams", "reinit_last_step", 1e-8)
    k1, k10 = find_row(c1, "adams", "keep_history", 1e-8), find_row(c10, "adams", "keep_history", 1e-8)
    k10b = find_row(c10, "adams", "keep_history", 1e-6)
    b10 = find_row(c10, "bdf", "reinit", 1e-8)
    if not (d1 and d10):
        return ""
    s = ["\n**The defaults follow from these tables: Adams, rtol 1e-8, atol 1e-10, `reinit`.**\n"]
    if b10:
        s.append(f"- **Adams, not BDF.** At the same tolerance BDF needs {b10['rhs_evals'] / d10['rhs_evals']:.1f} times "
                 f"the RHS evaluations at 10 kHz (a difference-quotient Jacobian at every restart) for no smaller error "
                 f"({b10['max_position_error_m']:.2g} m against {d10['max_position_error_m']:.2g} m): the plant is not stiff.")
    t1, t10 = find_row(c1, "adams", "reinit", 1e-9), find_row(c10, "adams", "reinit", 1e-9)
    a1, a10 = find_row(c1, "adams", "reinit", 1e-6), find_row(c10, "adams", "reinit", 1e-6)
    text = (f"- **rtol 1e-8.** The error at 1e-8 is {d1['max_position_error_m']:.2g} m at 1 kHz and "
            f"{d10['max_position_error_m']:.2g} m at 10 kHz, a few hundredths of a percent of the scenario's 1 m "
            f"tracking error.")
    if a1 and a10:
        text += (f" rtol 1e-6 leaves {a1['max_position_error_m']:.2g} m at 1 kHz (and {a10['max_position_error_m']:.2g} m "
                 f"at 10 kHz), too coarse for a reference simulator.")
    if t1 and t10:
        text += (f" 1e-9 costs {t10['rhs_evals'] / d10['rhs_evals']:.2f} times the RHS evaluations at 10 kHz "
                 f"({t1['rhs_evals'] / d1['rhs_evals']:.2f} at 1 kHz) for errors that are already far below what the "
                 f"results resolve.")
    s.append(text)
    if l1 and l10:
        s.append(f"- **`reinit`, not `reinit_last_step`.** Starting from the last step saves RHS evaluations at 10 kHz "
                 f"({l10['rhs_evals'] / d10['rhs_evals']:.2f} times the default's, error {l10['max_position_error_m']:.2g} m) "
                 f"but not at 1 kHz ({l1['rhs_evals'] / d1['rhs_evals']:.2f} times, with {l1['err_test_fails']:,} "
                 f"error-test failures and {l1['max_position_error_m']:.2g} m against {d1['max_position_error_m']:.2g} m): "
                 f"a step sized for the previous segment's order is too long for the order-1 restart.")
    if k1 and k10 and k10b:
        s.append(f"- **Not `keep_history`.** Running the Adams history across the rotor-speed jumps takes about one "
                 f"step per sample at 10 kHz (wall {k10['wall_s']:.2f} s against {d10['wall_s']:.2f} s), but its error "
                 f"no longer follows the tolerance ({k10b['max_position_error_m']:.2g} m at rtol 1e-6, "
                 f"{k10['max_position_error_m']:.2g} m at 1e-8): the error test does not see the jump in the history, so "
                 f"the tolerance no longer bounds the error. At 1 kHz it is {k1['max_position_error_m']:.2g} m against "
                 f"{d1['max_position_error_m']:.2g} m. The restart is needed.")
    return "\n".join(s) + "\n"


def why_not(R):
    p = R["profiles"]
    s = ["\n## Why the targets that are not met are not met\n"]
    sim = p.get("sim_1khz")
    if sim:
        g = sim["groups"]
        per = sim["per"]
        cv = g.get("CVODE (Debian -O0)", 0) / per
        s.append(f"- **The 1 kHz run (0.1 s).** A 100 s run has 100,000 control samples, so 0.1 s allows 1 us per "
                 f"sample, a few thousand instructions. A sample costs {sim['per_unit']:,.0f} instructions, of which "
                 f"{cv:,.0f} are inside CVODE itself: Debian 12 builds SUNDIALS 6.4.1 without optimisation (every loop "
                 f"counter lives on the stack; `objdump -d` of `N_VWSqrSumLocal_Serial`), and each sample restarts the "
                 f"integrator (order 1, a fresh step-size estimate) because the rotor speeds jump. The vector arithmetic "
                 f"is already compiled code (`src/sim/flight/serial_ops.cpp`), and still "
                 f"{g.get('N_Vector arithmetic (serial_ops.cpp)', 0) / per:,.0f} instructions per sample: CVODE "
                 f"calls a few hundred 12-element vector operations per sample; the rest of CVODE cannot be replaced. What "
                 f"would reach the target: an optimised SUNDIALS build (a project dependency decision), or a one-step "
                 f"integrator for the held intervals (ARKODE ERK restarts for free).")
    c, cf = p.get("cascade_double_bb-bsmc"), p.get("cascade_float_bb-bsmc")
    if c and cf:
        g, gf = c["groups"], cf["groups"]
        ns = R.get("cascade_step_ns", {}).get("bb-bsmc", {})
        s.append(f"- **The cascade step (150 ns double, 100 ns float).** bb-bsmc executes {c['per_unit']:,.0f} "
                 f"instructions per step in double and {cf['per_unit']:,.0f} in float (x86-64)"
                 + (f", {ns['double']:.0f} ns and {ns['float']:.0f} ns here" if 'double' in ns and 'float' in ns else "")
                 + f". libm takes {g.get('libm', 0) / c['per']:,.0f} of the double step and "
                 f"{gf.get('libm', 0) / cf['per']:,.0f} of the float step: float runs on bioquad's own sincos, atan2 "
                 f"and phi1 (`include/bioquad/elementary.hpp`, paper-notes C19); double keeps the C library by default "
                 f"because docs/results.md's rounding-sensitive figures (torque reversals of laws whose torque is "
                 f"constant up to rounding, flights that diverge under noise, a sign-switching law's one different "
                 f"decision) move with any change of double rounding; `-DBIOQUAD_ELEMENTARY_DOUBLE=1` switches double "
                 f"over too (what that buys and what it moves in docs/results.md: docs/elementary-double.md, "
                 f"`scripts/elementary_study.sh`). The rest is the laws' own arithmetic: the three shunting filters "
                 f"{g.get('controller: shunting filters', 0) / c['per']:,.0f} instructions, the angle and rate laws "
                 f"{g.get('controller: angle + rate laws', 0) / c['per']:,.0f}, the position law "
                 f"{g.get('controller: position law', 0) / c['per']:,.0f}, the mixer "
                 f"{g.get('controller: mixer', 0) / c['per']:,.0f} (this recorded flight saturates the rotors, so the "
                 f"mixer's saturation policy runs at every step)."
                 + (f" At this machine's rate the targets need {1 - 150 / ns['double']:.0%} of the double step's "
                    f"instructions gone and {1 - 100 / ns['float']:.0%} of the float step's."
                    if 'double' in ns and 'float' in ns else ""))
    rk = p.get("sim_1khz_rk4")
    run = R.get("processes", {}).get("runs", {}).get("1khz_100s_rk4_no_csv")
    if rk and run:
        g = rk["groups"]
        per = rk["per"]
        ns_per_sample = run["wall_s"] / 100000 * 1e9
        s.append(f"- **The rk4 flight (0.03 s).** 0.03 s for 100,000 samples is 300 ns per sample; one costs "
                 f"{rk['per_unit']:,.0f} instructions, {ns_per_sample:.0f} ns here (start-up included). libm "
                 f"{g.get('libm', 0) / per:,.0f} of them (double, see the cascade step: the plant's sincos and tan in "
                 f"four Runge-Kutta stages, the controller's sincos, atan2 and expm1), the controller's laws "
                 f"{(g.get('controller: shunting filters', 0) + g.get('controller: angle + rate laws', 0) + g.get('controller: position law', 0) + g.get('controller: mixer', 0)) / per:,.0f}, "
                 f"the four Runge-Kutta stages with the plant derivative inlined into them "
                 f"{(g.get('plant derivative + RHS wrapper', 0) + g.get('Runge-Kutta integrator (runge_kutta.cpp)', 0)) / per:,.0f}, "
                 f"the simulator loop and metrics {g.get('simulator loop and metrics', 0) / per:,.0f}, the rest "
                 f"{g.get('other', 0) / per:,.0f}. At this machine's rate "
                 f"the target needs about {rk['per_unit'] * 300 / ns_per_sample:,.0f} instructions per sample.")
    fc = p.get("sim_1khz_csv")
    if fc and sim:
        s.append(f"- **The full-rate CSV (0.25 s).** Logging every sample adds {fc['per_unit'] - sim['per_unit']:,.0f} "
                 f"instructions per sample (56 numbers: shortest round-trip `std::to_chars`), on top of a run that "
                 f"already misses 0.1 s.")
    return "\n".join(s) + "\n"


OPTIMISATIONS = """
## Optimisations made (issue 6)

Each is its own commit with the measurement that motivated it; results stay bit-identical (full-rate CSVs
compared with `cmp`, `bioquad_cvode_bench` counts unchanged).

| change | measured before | after |
|---|---|---|
| `src/sim/flight/serial_ops.cpp`: SUNDIALS' serial N_Vector arithmetic compiled with the project (Debian's is -O0) | 90,400 instructions per 1 kHz sample, 69 % in N_Vector loops (callgrind); 100 s at 1 kHz 1.02-1.13 s wall | about 50,000 per sample (see the profile above); 100 s at 1 kHz 0.33-0.52 s (same loaded machine) |
| `wrap_pi` without `fmod` in the common case (`include/bioquad/types.hpp`) | bb-bsmc 3,571 instructions per step (double), 3,483 (float) | 3,498 and 3,414 |
| `bioquad::sim::Restart` + `bioquad_cvode_bench --restarts`: restart strategies measured | restart strategy fixed | table above; default unchanged |

Decided by measurement, not changed:

- **Hoisting the mixer wrench out of the right-hand side.** The rotor speeds are held over a sample, so
  `mixer.wrench()` could be computed once per sample instead of once per RHS evaluation. It costs 7 ns of a
  ~35 ns derivative (`mixer_wrench/double`), 10-12 RHS evaluations per sample at 1 kHz: under 1 % of a
  sample's cost, not worth an API change in the library.
"""


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("processes")
    p.add_argument("--sim", required=True)
    p.add_argument("--rss", required=True, help="bioquad_bench_rss")
    p.add_argument("--long", type=float, default=1000)
    p.add_argument("--out", required=True)
    r = sub.add_parser("report")
    for a in ("--raw", "--build", "--root", "--md", "--json"):
        r.add_argument(a, required=True)
    r.add_argument("--elapsed-s", type=int, default=0)
    r.add_argument("--quick", default="0")
    args = ap.parse_args()
    if args.cmd == "processes":
        processes(args)
    else:
        report(args)


if __name__ == "__main__":
    main()
