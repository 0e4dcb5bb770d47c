#!/usr/bin/env python3
"""What -DBIOQUAD_ELEMENTARY_DOUBLE=1 buys and moves (docs/elementary-double.md; scripts/elementary_study.sh).

  elementary_study.py measure --default DIR --own DIR --out FILE.json [--quick]
      instructions (callgrind) and wall medians, interleaved, of the two builds
  elementary_study.py reproduce --default DIR --own DIR --work DIR --out FILE.json
      scripts/reproduce.py with each build's bioquad_sim into DIR (never docs/), the printed figures of
      each results.md against the committed docs/results.md
  elementary_study.py report --measure FILE.json --reproduce FILE.json --md FILE.md [--elapsed-s N]
      writes the document

DIR is a build directory configured by scripts/elementary_study.sh: `default` without the option, `own` with
-DBIOQUAD_ELEMENTARY_DOUBLE=ON. The helpers of bench/report.py (callgrind split, Google Benchmark JSON,
process wall time) and bench/campaign_bench.py (a campaign run, instructions per drone-step) are reused.
"""
import argparse
import difflib
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
import campaign_bench  # noqa: E402  (bench/campaign_bench.py)
import report as bench_report  # noqa: E402  (bench/report.py)

BUILDS = ("default", "own")
LABEL = {"default": "default (C library in double)", "own": "`-DBIOQUAD_ELEMENTARY_DOUBLE=ON`"}
# The targets (docs/benchmarks.md, docs/campaign.md)
CASCADE_TARGET_NS = 150
RK4_TARGET_MS = 30
CAMPAIGN_TARGET = 5e6
# The flights: what scripts/bench.sh and scripts/campaign_bench.sh measure
RK4_ARGS = ["--scenario", "disturbed", "--rate", "1000", "--controller", "bb-fbsmc", "--integrator", "rk4", "--quiet"]
RK4_STEPS = 100000  # 100 s at 1 kHz
CASCADE_STEPS = 4096
ROBUSTNESS = ROOT / "examples" / "campaigns" / "robustness.toml"
WALL_SHARD, CALLGRIND_SHARD = "1/500", "1/1000"


def log(msg):
    print(f"elementary_study: {msg}", file=sys.stderr, flush=True)


def exe(build, rel):
    return str(Path(build) / rel)


# ----------------------------------------------------------------------------------------------------
# measure
# ----------------------------------------------------------------------------------------------------
def callgrind_annotated(tmp, name, toggle, argv):
    """callgrind_annotate of one run (self costs), as scripts/bench.sh's cg()."""
    out, txt = tmp / f"cg_{name}.out", tmp / f"cg_{name}.txt"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
    if toggle:
        cmd.append(f"--toggle-collect={toggle}")
    subprocess.run(cmd + argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    txt.write_text(subprocess.run(["callgrind_annotate", "--threshold=100", str(out)], capture_output=True,
                                  text=True).stdout)
    return txt


def pairs_of(micro):
    """The pairs of bioquad_bench_micro's cascade_step/double/<pair>, in its order."""
    p = subprocess.run([micro, "--benchmark_list_tests=true", "--benchmark_filter=^cascade_step/double/"],
                       capture_output=True, text=True, check=True)
    return [line.split("/", 2)[2] for line in p.stdout.split()]


def cascade_walls(micro, min_time):
    """One pass of every double cascade step: pair -> CPU ns per step (report.py's figure: cpu_time)."""
    fd, path = tempfile.mkstemp(suffix=".json")
    os.close(fd)
    try:
        subprocess.run([micro, "--benchmark_filter=^cascade_step/double/", f"--benchmark_min_time={min_time}",
                        "--benchmark_repetitions=1", f"--benchmark_out={path}", "--benchmark_out_format=json"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        doc = json.load(open(path))
    finally:
        os.unlink(path)
    return {name.split("/", 2)[2]: bench_report.ns(b, "cpu_time")
            for name, b in bench_report.gbench_index(doc, "single").items()}


def commit():
    """The commit measured: HEAD, and whether tracked files differ from it."""
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                           text=True).stdout.strip()
    return head.strip() + (" + uncommitted changes" if dirty else "")


def measure(args):
    dirs = {"default": args.default, "own": args.own}
    quick = args.quick
    tmp = Path(tempfile.mkdtemp(prefix="elementary_study."))
    R = {"quick": quick, "load_before": " ".join(f"{x:.2f}" for x in os.getloadavg()), "commit": commit()}
    start = time.monotonic()
    try:
        pairs = pairs_of(exe(dirs["default"], "bench/bioquad_bench_micro"))
        if quick:
            pairs = pairs[:3]
        R["pairs"] = pairs
        # ---- instructions (callgrind; the load does not change them) ----
        cg = {b: {"cascade": {}} for b in BUILDS}
        if shutil.which("valgrind") is None:
            sys.exit("elementary_study.py: error: valgrind is needed (instruction counts are the primary figures)")
        for b in BUILDS:
            prof = exe(dirs[b], "bench/bioquad_bench_profile")
            for p in pairs:
                log(f"callgrind: cascade {p} double, {b}")
                t = callgrind_annotated(tmp, f"{b}_{p}", "*profiled_region*", [prof, "cascade", p, "double",
                                                                               str(CASCADE_STEPS)])
                s = bench_report.callgrind_split(str(t), CASCADE_STEPS)
                cg[b]["cascade"][p] = {"instructions": s["per_unit"], "libm": s["groups"].get("libm", 0) / s["per"]}
            dur = "2" if quick else "100"
            steps = int(float(dur) * 1000)
            log(f"callgrind: {dur} s rk4 flight, {b}")
            t = callgrind_annotated(tmp, f"{b}_rk4", None, [exe(dirs[b], "apps/bioquad_sim"), *RK4_ARGS,
                                                             "--duration", dur])
            s = bench_report.callgrind_split(str(t), steps)
            cg[b]["rk4"] = {"seconds": float(dur), "steps": steps, "instructions": s["per_unit"],
                            "libm": s["groups"].get("libm", 0) / steps}
            log(f"callgrind: robustness slice {CALLGRIND_SHARD if not quick else '1/1000'}, {b}")
            shard = "1/1000" if quick else CALLGRIND_SHARD
            c = campaign_bench.callgrind(Path(exe(dirs[b], "apps/bioquad_campaign")), ROBUSTNESS, tmp / "cg.csv", tmp,
                                         ["--shard", shard])
            c["shard"] = shard
            cg[b]["campaign"] = c
        R["callgrind"] = cg

        # ---- wall time, interleaved: default, own, default, own, ... ----
        rounds = 2 if quick else args.rounds
        R["rounds"] = rounds
        walls = {b: {"cascade": [], "rk4": [], "campaign": []} for b in BUILDS}
        min_time = 0.01 if quick else 0.1
        for i in range(rounds):
            log(f"wall: cascade steps, round {i + 1}/{rounds}")
            for b in BUILDS:
                walls[b]["cascade"].append(cascade_walls(exe(dirs[b], "bench/bioquad_bench_micro"), min_time))
        rk4_runs = 3 if quick else args.rk4_runs
        for i in range(rk4_runs):
            for b in BUILDS:
                r = bench_report.run_process(exe(dirs[b], "bench/bioquad_bench_rss"),
                                             [exe(dirs[b], "apps/bioquad_sim"), *RK4_ARGS])
                if r["exit"] != 0:
                    sys.exit(f"elementary_study.py: error: the rk4 flight of {b} exited with {r['exit']}")
                walls[b]["rk4"].append(r["wall_s"])
        log(f"wall: {rk4_runs} rk4 flights per build")
        shard = "1/1000" if quick else WALL_SHARD
        for i in range(rounds):
            log(f"wall: robustness slice {shard}, --threads 2, round {i + 1}/{rounds}")
            for b in BUILDS:
                wall, steps, rows, _, cpu = campaign_bench.fly(Path(exe(dirs[b], "apps/bioquad_campaign")), ROBUSTNESS,
                                                               tmp / "rob.csv", ["--threads", "2", "--shard", shard])
                walls[b]["campaign"].append({"wall_s": wall, "drone_steps": steps, "rows": rows, "cpu_s": cpu})
        R["campaign_shard"] = shard
        R["walls"] = walls
        R["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
        R["elapsed_s"] = time.monotonic() - start
        R["machine"] = bench_report.machine(str(ROOT))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    Path(args.out).write_text(json.dumps(R, indent=1) + "\n")


# ----------------------------------------------------------------------------------------------------
# reproduce: the printed figures of results.md
# ----------------------------------------------------------------------------------------------------
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:[.,]\d+)*(?:\.\d+)?(?:e[-+]?\d+)?(?![\w])")
# A figure: a number that is not part of a name (C19, E1-E12, Fig. 6a, bb-bsmc) -- see parse_doc.


def numbers(text):
    """(value text, start) of each number in text, Markdown code spans (names, formulas) left out."""
    out = []
    code = [(m.start(), m.end()) for m in re.finditer(r"`[^`]*`", text)]
    for m in NUMBER.finditer(text):
        if any(a <= m.start() < b for a, b in code):
            continue
        out.append((m.group(0), m.start()))
    return out


def template(text):
    """The text with every figure replaced by #: what must match for two lines to be compared figure by figure."""
    s, last = [], 0
    for v, i in numbers(text):
        s.append(text[last:i] + "#")
        last = i + len(v)
    s.append(text[last:])
    return "".join(s)


def parse_doc(text):
    """Every line of results.md as a unit: ('table', section, header, row key, cells) or ('prose', section, line).

    Headings are structure, not figures: they are kept for the location only."""
    units = []
    section = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"(#+)\s+(.*)", line)
        if m:
            level = len(m.group(1))
            section = section[:max(0, level - 2)] + [m.group(2)] if level >= 2 else []
            units.append(("heading", tuple(section), line))
            i += 1
            continue
        if line.startswith("|") and i + 1 < len(lines) and re.match(r"\|\s*-", lines[i + 1]):
            header = [c.strip() for c in line.strip().strip("|").split("|")]
            i += 2
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
                i += 1
            first = [r[0] for r in rows]
            two = len(set(first)) < len(first)  # the first column alone does not name the row
            for r in rows:
                key = (r[0] + " / " + r[1]) if two else r[0]
                units.append(("table", tuple(section), tuple(header), key.replace("`", ""), r, two))
            continue
        units.append(("prose", tuple(section), line))
        i += 1
    return units


def unit_template(u):
    if u[0] == "table":
        return ("table", u[1], u[2], u[3], tuple(template(c) for c in u[4]))
    if u[0] == "prose":
        return ("prose", u[1], template(u[2]))
    return u


def rms_of_row(u):
    """The row's own RMS error after 20 s [m] (the column of the metrics tables), if it has one."""
    header, cells = u[2], u[4]
    for h, c in zip(header, cells):
        if h.startswith("RMS err after 20 s"):
            n = numbers(c)
            return float(n[0][0].replace(",", "")) if n else None
    return None


def in_noise(section, row_key):
    return any("noise" in s.lower() for s in section) or row_key.split(" / ")[0] == "noise"


DIVERGE_M = 2.0  # an RMS error after 20 s of this many metres or more: a flight that diverges (4x the 0.5 m rule)


def classify(u, col, token, before_text, context):
    """The kind of a changed figure (paper-notes C19), by rule: see KIND_RULES."""
    section = u[1]
    if u[0] == "table":
        header = u[2][col]
        row_key = u[3]
        row_rms = rms_of_row(u)
        cell = u[4][col]
        rate_study = any(s.startswith("Control-rate study") for s in section)
        own_rms = None
        if rate_study and col > 0:
            own_rms = float(numbers(cell)[0][0])  # the cell is "RMS / torque TV"
        elif "RMS" in header or "lose tracking" in header:
            own_rms = float(before_text.replace(",", ""))
        if (row_rms is not None and row_rms >= DIVERGE_M) or (own_rms is not None and own_rms >= DIVERGE_M) \
                or (rate_study and "✗" in cell):
            return "diverging"
        if in_noise(section, row_key):
            return "noise"
        torque = re.search(r"torque|reversals", header, re.I) or (rate_study and token == 1) \
            or re.search(r"^(SMC|SAT|BSMC) (\[N m/s\]|reversals)", header)
        return "torque" if torque else "other"
    if in_noise(section, ""):
        return "noise"
    return "torque" if re.search(r"torque|reversals|\bTV\b", context, re.I) else "other"


KINDS = [
    ("torque", "torque reversals and torque TV of flights that are otherwise unchanged (where the torque is "
               "constant up to rounding, they count rounding noise)"),
    ("diverging", "flights that diverge"),
    ("noise", "sign-switching laws with sensor noise"),
    ("other", "other"),
]
KIND_RULES = (
    f"The rule, first match wins: **diverging** when the figure's row has an RMS error after 20 s of {DIVERGE_M:g} m "
    f"or more (the row's own column, or the figure itself when it is an RMS error, as in the lists of pairs that "
    f"lose tracking), or a rate-study cell marked ✗; **noise** when a heading above the figure, or its row (the "
    f"`noise` variant), names sensor noise; **torque** when its column is a torque TV or torque reversals column "
    f"(the second number of a rate-study cell; in prose, a line that speaks of torque, reversals or TV) and no "
    f"other figure of its row (of its cell, in the rate study) changes: the flight is the same but for the "
    f"torque's rounding; **other** otherwise (a torque figure in a row whose tracking figures change too is "
    f"\"other\": that flight changed).")


def location(u, col=None):
    sec = " › ".join(u[1]) if u[1] else "(top)"
    if u[0] == "table":
        return sec, u[3], u[2][col]
    return sec, "(prose)", ""


def compare(before, after):
    """Every figure of before against after. Lines are aligned by their templates (difflib); aligned lines are
    compared figure by figure; lines without a counterpart, or whose text around the figures changed, are
    reported as text changes."""
    A, B = parse_doc(before), parse_doc(after)
    ta, tb = [unit_template(u) for u in A], [unit_template(u) for u in B]
    sm = difflib.SequenceMatcher(a=ta, b=tb, autojunk=False)
    figures = 0
    changes, text_changes = [], []

    def figs(u):
        if u[0] == "table":
            return [(c, k, v) for c, cell in enumerate(u[4]) if c > (1 if u[5] else 0)
                    for k, (v, _) in enumerate(numbers(cell))]
        if u[0] == "prose":
            return [(None, k, v) for k, (v, _) in enumerate(numbers(u[2]))]
        return []

    def same_figures(ua, ub):
        nonlocal figures
        fa, fb = figs(ua), figs(ub)
        figures += len(fa)
        for (c, k, va), (_, _, vb) in zip(fa, fb):
            if va != vb:
                if ua[0] == "table":
                    sec, row, colname = location(ua, c)
                    context = ua[4][c]
                else:
                    sec, row, colname = location(ua)
                    pos = numbers(ua[2])[k][1]
                    context = ua[2][max(0, pos - 60):pos]
                kind = classify(ua, c, k, va, context if ua[0] == "prose" else "")
                rate_cell = ua[0] == "table" and any(x.startswith("Control-rate study") for x in ua[1])
                entry = {"section": sec, "row": row, "column": colname, "before": va, "after": vb, "kind": kind,
                         "cell": colname if rate_cell else None}
                if ua[0] == "table" and len(numbers(ua[4][c])) > 1:
                    entry["column"] = f"{colname} (number {k + 1} of the cell)"
                if ua[0] == "prose":
                    entry["context"] = re.sub(r"\s+", " ", context.split(". ")[-1]).replace("`", "").strip()[-70:]
                changes.append(entry)

    for op, a0, a1, b0, b1 in sm.get_opcodes():
        if op == "equal":
            for i, j in zip(range(a0, a1), range(b0, b1)):
                same_figures(A[i], B[j])
            continue
        # Lines whose words changed: paired in order when the block has as many lines on both sides and each
        # pair as many figures (compared figure by figure, the words reported); else every figure of the old
        # lines counts as changed.
        paired = op == "replace" and a1 - a0 == b1 - b0 and all(
            A[i][0] == B[j][0] and len(figs(A[i])) == len(figs(B[j])) for i, j in zip(range(a0, a1), range(b0, b1)))
        if paired:
            for i, j in zip(range(a0, a1), range(b0, b1)):
                same_figures(A[i], B[j])
        else:
            for i in range(a0, a1):
                figures += len(figs(A[i]))
        text_changes.append({"before": [render(A[i]) for i in range(a0, a1)],
                             "after": [render(B[j]) for j in range(b0, b1)],
                             "figures": 0 if paired else sum(len(figs(A[i])) for i in range(a0, a1)),
                             "section": location(A[a0])[0] if a0 < a1 else location(B[b0])[0] if b0 < b1 else ""})
    # A torque figure counts rounding only while the flight is otherwise the same: a row (or rate-study cell)
    # whose other figures changed too flew another flight, and its torque figures are "other" with them.
    others = [o for o in changes if o["kind"] == "other" and o["row"] != "(prose)"]

    def flew_otherwise(c):
        return any(o["section"] == c["section"] and o["row"] == c["row"] and (c["cell"] is None or o["cell"] == c["cell"])
                   for o in others)

    for c in changes:
        if c["kind"] == "torque" and c["row"] != "(prose)" and flew_otherwise(c):
            c["kind"] = "other"
    return {"figures": figures, "changes": changes, "text_changes": text_changes,
            "identical": before == after}


def render(u):
    if u[0] == "table":
        return "| " + " | ".join(u[4]) + " |"
    return u[2]


def reproduce(args):
    committed = (ROOT / "docs" / "results.md").read_text()
    out = {"commit": commit()}
    for b, d in (("default", args.default), ("own", args.own)):
        work = Path(args.work) / b
        docs = work / "docs"
        if docs.resolve() == (ROOT / "docs").resolve():
            sys.exit("elementary_study.py: error: refusing to write into docs/")
        shutil.rmtree(work, ignore_errors=True)
        docs.mkdir(parents=True)
        log(f"scripts/reproduce.py with the {b} build's bioquad_sim into {docs}")
        start = time.monotonic()
        subprocess.run([sys.executable, str(ROOT / "scripts" / "reproduce.py"), "--sim", exe(d, "apps/bioquad_sim"),
                        "--work", str(work / "runs"), "--docs", str(docs), "--jobs", str(args.jobs)],
                       check=True, stdout=subprocess.DEVNULL)
        elapsed = time.monotonic() - start
        text = (docs / "results.md").read_text()
        out[b] = {"elapsed_s": elapsed, "vs_committed": compare(committed, text)}
        log(f"{b}: {elapsed:.0f} s, {len(out[b]['vs_committed']['changes'])} figures differ from docs/results.md")
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


# ----------------------------------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------------------------------
def med(xs):
    return statistics.median(xs)


def pct(a, b):
    return f"{100 * (b - a) / a:+.1f} %"


def summarise(M):
    """Medians and targets from the measurement JSON."""
    W, C = M["walls"], M["callgrind"]
    S = {b: {} for b in BUILDS}
    for b in BUILDS:
        S[b]["cascade_ns"] = {p: med([r[p] for r in W[b]["cascade"]]) for p in M["pairs"]}
        worst = max(M["pairs"], key=lambda p: S[b]["cascade_ns"][p])
        S[b]["cascade_worst"] = (worst, S[b]["cascade_ns"][worst])
        S[b]["rk4_ms"] = 1e3 * med(W[b]["rk4"])
        S[b]["campaign_rate"] = med([r["drone_steps"] / r["wall_s"] for r in W[b]["campaign"]])
        S[b]["campaign_cpu_ns"] = med([1e9 * r["cpu_s"] / r["drone_steps"] for r in W[b]["campaign"]])
        S[b]["campaign_instr"] = C[b]["campaign"]["per_drone_step"]["total"]
        S[b]["campaign_libm"] = C[b]["campaign"]["per_drone_step"]["libm"]
        worst_i = max(M["pairs"], key=lambda p: C[b]["cascade"][p]["instructions"])
        S[b]["cascade_instr_worst"] = (worst_i, C[b]["cascade"][worst_i]["instructions"])
    return S


def met(ok):
    return "met" if ok else "not met"


def report(args):
    M = json.loads(Path(args.measure).read_text())
    P = json.loads(Path(args.reproduce).read_text())
    S = summarise(M)
    C = M["callgrind"]
    mach = M["machine"]
    if P["commit"].split()[0] != M["commit"].split()[0]:
        sys.exit(f"elementary_study.py: error: measured at {M['commit']}, reproduced at {P['commit']}")
    L = []
    w = L.append
    own, dflt = S["own"], S["default"]
    w("# Double on bioquad's own elementary functions: what `BIOQUAD_ELEMENTARY_DOUBLE` buys and moves\n")
    w(f"Generated by `scripts/elementary_study.sh` (`scripts/elementary_study.py`); do not edit by hand, re-run the "
      f"script. Commit measured: {M['commit']}. "
      "It builds the simulator and the benchmarks twice, by default (double on the C library's sin, cos, atan2, "
      "tan, expm1) and with `-DBIOQUAD_ELEMENTARY_DOUBLE=ON` (double on `include/bioquad/elementary.hpp` as "
      "float always is; `docs/paper-notes.md` C19), measures both in one run and reproduces `docs/results.md` "
      "with each build into a scratch directory.")
    if M["quick"]:
        w("\n**QUICK=1 run: short runs, figures not representative.**")
    w(f"\nMachine: {mach['cpu']} ({mach['cores']} cores, shared), {mach['compiler']}, Release (`-O3 -DNDEBUG`); "
      f"{mach['date']}; load average {M['load_before']} before the measurements, {M['load_after']} after (2 cores: "
      f"above ~1 means other work shared the CPU, which the instruction counts do not see); the measurements took "
      f"{M['elapsed_s']:.0f} s, the two reproductions {P['default']['elapsed_s']:.0f} s and {P['own']['elapsed_s']:.0f} s"
      + (f", the whole run with the builds {args.elapsed_s} s." if args.elapsed_s else "."))

    # ---- conclusion ----
    d = P["own"]["vs_committed"]
    counts = {k: sum(1 for c in d["changes"] if c["kind"] == k) for k, _ in KINDS}
    changed = len(d["changes"]) + sum(t["figures"] for t in d["text_changes"])
    w("\n## Conclusion\n")
    w(f"With the option: the slowest double cascade step {own['cascade_worst'][1]:.0f} ns "
      f"(`{own['cascade_worst'][0]}`; target {CASCADE_TARGET_NS} ns): "
      f"**{met(own['cascade_worst'][1] <= CASCADE_TARGET_NS)}** (default {dflt['cascade_worst'][1]:.0f} ns); "
      f"the 100 s rk4 flight {own['rk4_ms']:.1f} ms (target {RK4_TARGET_MS} ms): "
      f"**{met(own['rk4_ms'] <= RK4_TARGET_MS)}** (default {dflt['rk4_ms']:.1f} ms); "
      f"the campaign's robustness slice {own['campaign_rate'] / 1e6:.2f} M drone-steps/s (target "
      f"{CAMPAIGN_TARGET / 1e6:g} M): **{met(own['campaign_rate'] >= CAMPAIGN_TARGET)}** (default "
      f"{dflt['campaign_rate'] / 1e6:.2f} M). Instructions: rk4 control step "
      f"{C['default']['rk4']['instructions']:,.0f} → {C['own']['rk4']['instructions']:,.0f} "
      f"({pct(C['default']['rk4']['instructions'], C['own']['rk4']['instructions'])}), drone-step "
      f"{dflt['campaign_instr']:,.0f} → {own['campaign_instr']:,.0f} "
      f"({pct(dflt['campaign_instr'], own['campaign_instr'])}), the most expensive cascade step "
      f"(`{dflt['cascade_instr_worst'][0]}`) {dflt['cascade_instr_worst'][1]:,.0f} → "
      f"{C['own']['cascade'][dflt['cascade_instr_worst'][0]]['instructions']:,.0f}. "
      f"`docs/results.md`: {changed} of its {d['figures']} printed numbers change: "
      + ", ".join(f"{counts[k]} {k}" for k, _ in KINDS)
      + (f", {sum(t['figures'] for t in d['text_changes'])} in lines whose text changes too" if d["text_changes"] else "")
      + f"; {d['figures'] - changed} unchanged. "
      + ("The default build reproduces the committed `docs/results.md` byte for byte."
         if P["default"]["vs_committed"]["identical"] else
         f"**The default build does not reproduce the committed `docs/results.md`** "
         f"({len(P['default']['vs_committed']['changes'])} figures differ): the comparison below mixes that in."))

    # ---- instructions ----
    w("\n## Instructions (valgrind's callgrind: the load does not change them)\n")
    w(f"Per double cascade step (`bioquad_bench_profile cascade <pair> double {CASCADE_STEPS}`, the recorded "
      "flight of `bench/flight.hpp`, only `profiled_region` counted, as `scripts/bench.sh`); \"libm\" is the "
      "self cost of the C library's math functions (`bench/report.py`'s split).\n")
    w("| pair | default | with the option | change | libm, default | libm, with the option |\n|---|---|---|---|---|---|")
    for p in M["pairs"]:
        a, b = C["default"]["cascade"][p], C["own"]["cascade"][p]
        w(f"| `{p}` | {a['instructions']:,.0f} | {b['instructions']:,.0f} | {pct(a['instructions'], b['instructions'])} "
          f"| {a['libm']:,.0f} | {b['libm']:,.0f} |")
    ra, rb = C["default"]["rk4"], C["own"]["rk4"]
    ca, cb = C["default"]["campaign"], C["own"]["campaign"]
    w(f"\nThe {ra['seconds']:g} s disturbed flight at 1 kHz with rk4 and `bb-fbsmc` (`bioquad_sim "
      f"{' '.join(RK4_ARGS)}`), the whole process (start-up included) per control step, and the robustness slice "
      f"of `scripts/campaign_bench.sh` (shard {ca['shard']} of `examples/campaigns/robustness.toml`, one thread, "
      f"{ca['drone_steps']:,} drone-steps; `bench/campaign_bench.py`'s split) per drone-step:\n")
    w("| | default | with the option | change |\n|---|---|---|---|")
    w(f"| rk4 flight: per control step | {ra['instructions']:,.0f} | {rb['instructions']:,.0f} | "
      f"{pct(ra['instructions'], rb['instructions'])} |")
    w(f"| rk4 flight: of which libm | {ra['libm']:,.0f} | {rb['libm']:,.0f} | |")
    pa, pb = ca["per_drone_step"], cb["per_drone_step"]
    for key, text in (("total", "total"), ("integration", "integration of the plant"),
                      ("noise", "sensor noise"), ("rest_of_flight", "controller, reference, metrics, limits"),
                      ("runner", "campaign runner"), ("libm", "of all these, libm")):
        w(f"| robustness slice: {text}, per drone-step | {pa[key]:,.0f} | {pb[key]:,.0f} | "
          f"{pct(pa[key], pb[key]) if pa[key] else ''} |")

    # ---- wall ----
    rounds = M["rounds"]
    w("\n## Wall time (interleaved: default, option, default, option, ...; medians)\n")
    w(f"Double cascade step: `bioquad_bench_micro --benchmark_filter=^cascade_step/double/`, CPU time per step "
      f"(the figure of `docs/benchmarks.md`), the median of {rounds} runs of each build.\n")
    w("| pair | default [ns] | with the option [ns] | ratio | target 150 ns, with the option |\n|---|---|---|---|---|")
    for p in M["pairs"]:
        a, b = dflt["cascade_ns"][p], own["cascade_ns"][p]
        w(f"| `{p}` | {a:.0f} | {b:.0f} | {b / a:.2f} | {met(b <= CASCADE_TARGET_NS)} |")
    wa, wb = M["walls"]["default"], M["walls"]["own"]
    w(f"\nThe 100 s rk4 flight as a whole process (`bioquad_bench_rss`, wall clock), median of {len(wa['rk4'])} runs "
      f"each; the robustness slice (shard {M['campaign_shard']}, `--threads 2`, "
      f"{wa['campaign'][0]['drone_steps']:,} drone-steps, start-up and output included), median of "
      f"{len(wa['campaign'])} runs each:\n")
    w("| | default | with the option | ratio | target | with the option |\n|---|---|---|---|---|---|")
    w(f"| 100 s rk4 flight [ms] | {dflt['rk4_ms']:.1f} | {own['rk4_ms']:.1f} | {own['rk4_ms'] / dflt['rk4_ms']:.2f} | "
      f"≤ {RK4_TARGET_MS} ms | {met(own['rk4_ms'] <= RK4_TARGET_MS)} |")
    w(f"| robustness slice [M drone-steps/s] | {dflt['campaign_rate'] / 1e6:.2f} | {own['campaign_rate'] / 1e6:.2f} | "
      f"{own['campaign_rate'] / dflt['campaign_rate']:.2f} | ≥ {CAMPAIGN_TARGET / 1e6:g} M | "
      f"{met(own['campaign_rate'] >= CAMPAIGN_TARGET)} |")
    w(f"| robustness slice: CPU time per drone-step [ns] | {dflt['campaign_cpu_ns']:.0f} | {own['campaign_cpu_ns']:.0f} "
      f"| {own['campaign_cpu_ns'] / dflt['campaign_cpu_ns']:.2f} | | |")
    w("\nAll runs: " + "; ".join(
        f"{b} rk4 " + ", ".join(f"{1e3 * x:.1f}" for x in M["walls"][b]["rk4"]) + " ms" for b in BUILDS) + "; " +
      "; ".join(f"{b} slice " + ", ".join(f"{r['drone_steps'] / r['wall_s'] / 1e6:.2f}" for r in M["walls"][b]["campaign"])
                + " M/s" for b in BUILDS) + ".")

    # ---- results.md ----
    w("\n## What the option moves in `docs/results.md`\n")
    w(f"`scripts/reproduce.py` with each build's `bioquad_sim`, into a scratch directory "
      f"({P['default']['elapsed_s']:.0f} s and {P['own']['elapsed_s']:.0f} s), each `results.md` compared with the "
      "committed one number by number: lines are aligned by their text with the numbers taken out, then each "
      "number of a table cell or a prose line is compared as printed (headings, the first column of a table and "
      "numbers inside code spans are names, not figures).")
    dd = P["default"]["vs_committed"]
    w(f"\nDefault build against the committed file: "
      + ("byte for byte identical." if dd["identical"] else
         f"{len(dd['changes'])} figures and {len(dd['text_changes'])} lines differ (the committed file is not "
         f"what this commit's default build prints)."))
    w(f"\nWith the option: {d['figures']} numbers, {d['figures'] - changed} unchanged, {changed} changed:\n")
    w("| kind (paper-notes C19) | changed figures |\n|---|---|")
    for k, text in KINDS:
        w(f"| {text} | {counts[k]} |")
    if d["text_changes"]:
        w(f"| in lines whose words change too (listed after the table) | {sum(t['figures'] for t in d['text_changes'])} |")
    w("\n" + KIND_RULES + "\n")
    sections = []
    for c in d["changes"]:
        if c["section"] not in sections:
            sections.append(c["section"])
    if sections:
        w("By section:\n")
        w("| section | " + " | ".join(k for k, _ in KINDS) + " |\n|---|" + "---|" * len(KINDS))
        for sec in sections:
            w(f"| {sec} | " + " | ".join(str(sum(1 for c in d["changes"] if c["section"] == sec and c["kind"] == k))
                                      for k, _ in KINDS) + " |")
        w("")
    if d["changes"]:
        w("| kind | section | row | column | before | after |\n|---|---|---|---|---|---|")
        order = {k: i for i, (k, _) in enumerate(KINDS)}
        for c in sorted(d["changes"], key=lambda c: order[c["kind"]]):
            col = c["column"] if c["row"] != "(prose)" else f"…{c.get('context', '')}"
            w(f"| {c['kind']} | {c['section']} | {c['row']} | {col.replace('|', '/')} | {c['before']} | {c['after']} |")
    for t in d["text_changes"]:
        w(f"\nLines that change beyond their numbers ({t['section']}):\n")
        w("```diff")
        for line in t["before"]:
            w(f"- {line}")
        for line in t["after"]:
            w(f"+ {line}")
        w("```")
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--default", required=True)
    m.add_argument("--own", required=True)
    m.add_argument("--out", required=True)
    m.add_argument("--rounds", type=int, default=5, help="interleaved rounds of the cascade and campaign walls")
    m.add_argument("--rk4-runs", type=int, default=15)
    m.add_argument("--quick", action="store_true")
    r = sub.add_parser("reproduce")
    r.add_argument("--default", required=True)
    r.add_argument("--own", required=True)
    r.add_argument("--work", required=True)
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--out", required=True)
    p = sub.add_parser("report")
    p.add_argument("--measure", required=True)
    p.add_argument("--reproduce", required=True)
    p.add_argument("--md", required=True)
    p.add_argument("--elapsed-s", type=int, default=0)
    a = ap.parse_args()
    if a.cmd == "measure":
        measure(a)
    elif a.cmd == "reproduce":
        reproduce(a)
    else:
        Path(a.md).write_text(report(a))


if __name__ == "__main__":
    main()
