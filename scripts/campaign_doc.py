#!/usr/bin/env python3
"""Helpers of scripts/campaign.sh: `run` flies a campaign and records its wall time, peak resident memory and
throughput (drone-steps per second: control samples flown, summed over the rows, per second of wall
time); `splice` writes the table and those figures into docs/campaign.md between <!-- campaign:begin -->
and <!-- campaign:end -->; `losses` says, per pair, which limit binds in the flights that fail
(between <!-- campaign-losses:begin --> and <!-- campaign-losses:end -->); `limits` flies the campaign's pairs whose own limits differ from the common set
(docs/controllers.md, "Limits"; a pair's position law is the first part of its name) both ways, at their own
limits and at the common limits, and the pairs whose every loop has rates of its own (px4) at those loop
rates too, the same flights, and writes the side-by-side table between <!-- campaign-limits:begin --> and
<!-- campaign-limits:end -->."""
import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import limits  # noqa: E402  (the common limits and each baseline's own)

BEGIN, END = "<!-- campaign:begin -->", "<!-- campaign:end -->"
LIMITS_BEGIN, LIMITS_END = "<!-- campaign-limits:begin -->", "<!-- campaign-limits:end -->"
LOSSES_BEGIN, LOSSES_END = "<!-- campaign-losses:begin -->", "<!-- campaign-losses:end -->"
METRIC = "rms_position_error_after_transient_m"
TIMES = [("time_at_tilt_limit_s", "tilt limit"), ("time_at_position_integral_limit_s", "outer integral at bound"),
         ("time_at_rate_integral_limit_s", "rate integral at bound"), ("time_at_rotor_limits_s", "rotors at limits")]


def count(path):
    """(data rows, drone-steps) of a rows file; (0, 0) when it does not exist."""
    samples = rows = 0
    try:
        f = open(path)
    except FileNotFoundError:
        return 0, 0
    with f:
        header = None
        for line in f:
            if line.startswith("#"):
                continue
            fields = line.split(",")
            if header is None:
                header = fields
                col = header.index("samples")
                continue
            if line.endswith("\n"):  # a row cut by a kill is dropped by --resume
                samples += int(fields[col])
                rows += 1
    return rows, samples


def run(a):
    rows_before, steps_before = count(a.rows) if a.resume else (0, 0)
    start = time.monotonic()
    cmd = [a.campaign, a.spec, "--threads", str(a.threads), "--shard", a.shard, "--out", a.rows]
    r = subprocess.run(cmd + (["--resume"] if a.resume else []))
    wall = time.monotonic() - start
    if r.returncode != 0:
        print(f"campaign_doc.py: error: bioquad_campaign exited with {r.returncode}", file=sys.stderr)
        return r.returncode
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rows, samples = count(a.rows)
    flown = samples - steps_before
    stats = {"rows": rows, "drone_steps": samples, "threads": a.threads, "shard": a.shard, "peak_rss_kb": peak_kb,
             "rows_flown_by_this_run": rows - rows_before, "wall_s_of_this_run": wall,
             "drone_steps_per_s": flown / wall, "load_average_after": " ".join(f"{x:.2f}" for x in os.getloadavg())}
    with open(a.stats, "w") as f:
        json.dump(stats, f, indent=1)
    print(json.dumps(stats))
    return 0


def splice(a):
    stats = json.load(open(a.stats))
    stats.setdefault("rows_flown_by_this_run", stats["rows"])  # a stats file of a run without --resume
    stats.setdefault("wall_s_of_this_run", stats.get("wall_s", 0))
    stats.setdefault("load_average_after", "not recorded")
    table = open(a.table).read().strip()
    resumed = stats["rows_flown_by_this_run"] != stats["rows"]
    text = (f"{table}\n\nFlown by `scripts/campaign.sh` at commit {a.commit}: {stats['rows']:,} rows (shard "
            f"{stats['shard']}), {stats['drone_steps']:,} drone-steps"
            + (f"; the last run (`--resume`) flew {stats['rows_flown_by_this_run']:,} of the rows" if resumed else "")
            + f" in {stats['wall_s_of_this_run']:.0f} s of wall time with {stats['threads']} threads on the shared "
            f"2-core machine (load average {stats['load_average_after']} at the end), "
            f"{stats['drone_steps_per_s'] / 1e6:.2f} M drone-steps/s, peak resident memory "
            f"{stats['peak_rss_kb'] / 1024:.1f} MiB.\n\n"
            "![pass rate](figures/campaign_pass_rate.png)\n"
            "![RMS error after the transient, box plot](figures/campaign_rms_position_error_after_transient_m_box.png)\n"
            "![RMS error after the transient, CDF](figures/campaign_rms_position_error_after_transient_m_cdf.png)\n"
            "![RMS error against the plant's mass](figures/campaign_rms_position_error_after_transient_m_vs_vehicle_mass_kg.png)\n"
            "![RMS error against the motor time constant](figures/campaign_rms_position_error_after_transient_m_vs_motor_time_constant_s.png)\n"
            "![RMS error against the gyro noise](figures/campaign_rms_position_error_after_transient_m_vs_noise_rate_radps.png)")
    doc = open(a.doc).read()
    if BEGIN not in doc or END not in doc:
        print(f"campaign_doc.py: error: {a.doc} has no {BEGIN} ... {END} block", file=sys.stderr)
        return 2
    doc = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: f"{BEGIN}\n{text}\n{END}", doc, flags=re.S)
    open(a.doc, "w").write(doc)
    return 0


def flight_scenario(campaign, spec, controller):
    """The complete scenario file of flight 0 with `controller` (every key; the limits are not sampled)."""
    out = subprocess.run([campaign, spec, "--rerun", "0", "--controller", controller, "--scenario-out", "-"],
                         capture_output=True, text=True, check=True).stdout
    return tomllib.loads(out)


WAYS = ("own", "common", "rates")  # own limits; the common limits; own limits at the source's own loop rates


def limits_specs(a):
    """Campaign files in a.out_dir, each with a `fixed` [[vary]] per changed key added last (every earlier draw
    of each flight is unchanged): the spec's pairs whose limits differ from the common set at their own limits
    ("own") and at the common limits ("common"), and the pairs whose every loop has rates of its own
    (scripts/limits.py) at their own limits and those loop rates ("rates"). Returns ({way: path},
    {pair: flight 0's scenario}, {way: [pairs]}); ({}, {}, {}) when no pair differs."""
    text = open(a.spec).read()
    spec = tomllib.loads(text)
    names = [c if isinstance(c, str) else c["name"] for c in spec["controllers"]]
    scen = {c: flight_scenario(a.campaign, a.spec, c) for c in names if limits.has_own_table(c)}
    differ = [c for c in names if c in scen and limits.limits_of(scen[c], c) != limits.common_limits(scen[c])]
    rated = [c for c in names if c in scen and limits.own_loop_rates(c)]
    if not differ and not rated:
        return {}, {}, {}
    base = (Path(a.spec).parent / spec["scenario"]).resolve() if spec["scenario"].endswith(".toml") else spec["scenario"]

    def fixed(key, value, why):
        return f'\n[[vary]]  # {why} (scripts/limits.py)\nkey = "{key}"\ndistribution = "fixed"\nvalue = {value}\n'

    def entry(c, rate=None):
        if rate is None and isinstance(c, str):
            return f'"{c}"'
        name = c if isinstance(c, str) else c["name"]
        return "{ name = " + f'"{name}", control_rate_hz = {rate if rate is not None else c["control_rate_hz"]!r}' + " }"
    by_name = {(c if isinstance(c, str) else c["name"]): c for c in spec["controllers"]}
    plan = {}
    if differ:
        plan["own"] = (", ".join(entry(by_name[c]) for c in differ), "")
        sets = dict.fromkeys(kv for c in differ for kv in limits.common_sets(scen[c], c))  # pairs may share a table
        plan["common"] = (plan["own"][0], "".join(fixed(*kv.split("=", 1), "the common limits") for kv in sets))
    if rated:
        rates = {tuple(sorted(limits.own_loop_rates(c).items())) for c in rated}
        if len(rates) != 1:  # one campaign file flies one set of loop rates
            raise SystemExit(f"campaign_doc.py: error: pairs {rated} have different own loop rates")
        r = limits.own_loop_rates(rated[0])
        plan["rates"] = (", ".join(entry(by_name[c], r["control_rate_hz"]) for c in rated),
                         "".join(fixed(f"controller.{k}", r[k], "the source's own loop rates")
                                 for k in ("attitude_rate_hz", "position_rate_hz")))
    os.makedirs(a.out_dir, exist_ok=True)
    paths = {}
    for way, (listed, extra) in plan.items():
        body = re.sub(r"^controllers = \[.*?^\]\n", lambda _: f"controllers = [{listed}]\n", text, count=1,
                      flags=re.S | re.M)
        body = re.sub(r'^scenario = "[^"]*"', lambda _: f'scenario = "{base}"', body, count=1, flags=re.M)
        path = os.path.join(a.out_dir, f"{Path(a.spec).stem}-{way}.toml")
        named = re.sub(r'^name = "([^"]*)"', lambda m: f'name = "{m.group(1)}-limits-{way}"', body, count=1, flags=re.M)
        Path(path).write_text(named + extra)
        paths[way] = path
    flown = {"own": differ, "common": differ, "rates": rated}
    return paths, {c: scen[c] for c in names if c in differ or c in rated}, {w: flown[w] for w in paths}


def way_label(c, way, scen):
    """The limits (and loop rates) `c` flies with in `way`: 'own: tilt 45°, ...', 'common: ...'."""
    lim = limits.common_limits(scen) if way == "common" else limits.limits_of(scen, c)
    label = ("common: " if way == "common" else "own: ") + limits.describe(lim)
    rates = limits.own_loop_rates(c) if way == "rates" else None
    return label + (f"; own loop rates: {limits.describe_rates(rates)}" if rates else
                    f"; every loop at {scen['control_rate_hz']:g} Hz")


def limits_table(rows_by_way, scen, flown):
    """The side-by-side table: per pair and way, the pass rate, faults, the metric and the time at each limit,
    split between the flights that pass and those that fail."""
    import campaign_report
    import numpy as np
    head = ("| controller | limits | rows | pass rate | faults | " + METRIC + " median | 95th percentile | " +
            " | ".join(f"{t} [s], median: passed / failed" for _, t in TIMES) + " |")
    lines = [head, "|" + "---|" * (7 + len(TIMES))]
    facts = []
    loaded = {way: campaign_report.load_rows(path) for way, path in rows_by_way.items()}
    for c in scen:
        for way in (w for w in WAYS if c in flown.get(w, ())):
            meta, header, rows = loaded[way]
            mine = [r for r in rows if r[header.index("controller")] == c]
            ok = [r for r in mine if r[header.index("pass")] == "true"]
            bad = [r for r in mine if r[header.index("pass")] != "true"]
            faults = sum(r[header.index("status")] == "fault" for r in mine)
            m = campaign_report.column(header, mine, METRIC)
            m = m[~np.isnan(m)]

            def med(key, of):
                v = campaign_report.column(header, mine, key, of) if of else np.array([])
                v = v[~np.isnan(v)]
                return f"{np.median(v):.3g}" if v.size else "-"
            lines.append(f"| `{c}` | {way_label(c, way, scen[c])} | {len(mine)} | {100 * len(ok) / len(mine):.1f} % | "
                         f"{faults} | {np.median(m):.4g} | {np.percentile(m, 95):.4g} | " +
                         " | ".join(f"{med(k, ok)} / {med(k, bad)}" for k, _ in TIMES) + " |")
            facts.append((c, way, len(ok), len(mine)))
    return "\n".join(lines), facts


PHRASE = {"own": "at its own limits", "common": "at the common limits", "rates": "at its own limits and loop rates"}


def limits_cmd(a):
    paths, scen, flown = limits_specs(a)
    if not paths:
        text = "No pair of the campaign has limits of its own: every pair flies at the common limits."
        rows_by_way = {}
    else:
        rows_by_way = {}
        for way, spec in paths.items():
            rows = os.path.join(a.out_dir, f"{way}.csv")
            if os.path.exists(rows):
                os.remove(rows)
            start = time.monotonic()
            r = subprocess.run([a.campaign, spec, "--threads", str(a.threads), "--shard", a.shard, "--out", rows, "--quiet"])
            if r.returncode != 0:
                print(f"campaign_doc.py: error: bioquad_campaign {spec} exited with {r.returncode}", file=sys.stderr)
                return r.returncode
            rows_by_way[way] = rows
            print(f"{spec}: {time.monotonic() - start:.0f} s", file=sys.stderr)
        table, facts = limits_table(rows_by_way, scen, flown)
        said = " ".join(f"`{c}` passes " + ", ".join(f"{p} of {n} flights {PHRASE[w]}" for c2, w, p, n in facts if c2 == c)
                        + "." for c in scen)
        text = (f"{table}\n\n{said} The times at each limit are per flight (the summary metrics of docs/simulator.md), "
                f"their medians taken over the flights that pass and over those that fail (\"-\": none). Flown by "
                f"`scripts/campaign.sh` (`campaign_doc.py limits`) at commit {a.commit}: shard {a.shard} of "
                f"`{os.path.basename(a.spec)}`'s flights with these pairs only, each way, {a.threads} threads.")
    if not a.doc:
        print(text)
        return 0
    doc = open(a.doc).read()
    if LIMITS_BEGIN not in doc or LIMITS_END not in doc:
        print(f"campaign_doc.py: error: {a.doc} has no {LIMITS_BEGIN} ... {LIMITS_END} block", file=sys.stderr)
        return 2
    doc = re.sub(re.escape(LIMITS_BEGIN) + ".*?" + re.escape(LIMITS_END), lambda _: f"{LIMITS_BEGIN}\n{text}\n{LIMITS_END}",
                 doc, flags=re.S)
    open(a.doc, "w").write(doc)
    return 0


def losses_table(rows_path):
    """Per controller of a rows file: how many flights fail, how many by a fault, and over the failing
    flights the share with each limit binding at all and its median time; the last column names the limit
    binding in most failing flights, of those binding in as many the one whose median time there exceeds the
passing flights' most ("none": no limit binds in any of them)."""
    import campaign_report
    import numpy as np
    meta, header, rows = campaign_report.load_rows(rows_path)
    head = ("| controller | rows | failed | of them faults (cause) | " +
            " | ".join(f"{t}: failed flights at it, median [s]" for _, t in TIMES) +
            " | binds in most failed flights (median over the passing flights) |")
    lines = [head, "|" + "---|" * (5 + len(TIMES))]
    for c in meta["controllers"].replace(",", " ").split():
        mine = [r for r in rows if r[header.index("controller")] == c]
        bad = [r for r in mine if r[header.index("pass")] != "true"]
        ok = [r for r in mine if r[header.index("pass")] == "true"]
        faults = sum(r[header.index("status")] == "fault" for r in bad)
        causes = {}
        for r in bad:
            if r[header.index("status")] == "fault":
                causes[r[header.index("fault_cause")]] = causes.get(r[header.index("fault_cause")], 0) + 1
        cause = (" (" + ", ".join(f"{k} {n}" for k, n in sorted(causes.items())) + ")") if causes else ""
        cells, share, excess, passing = [], {}, {}, {}
        for key, title in TIMES:
            v = campaign_report.column(header, mine, key, bad) if bad else np.array([])
            v = v[~np.isnan(v)]
            share[title] = int((v > 0).sum())
            cells.append(f"{share[title]} of {len(bad)}, {np.median(v):.3g}" if v.size else "-")
            w = campaign_report.column(header, mine, key, ok) if ok else np.array([])
            w = w[~np.isnan(w)]
            passing[title] = f"{np.median(w):.3g} s" if w.size else None
            # how much longer the failed flights are at it than the passing ones (the tie-break)
            excess[title] = (np.median(v) if v.size else 0) - (np.median(w) if w.size else 0)
        # the limit binding in most failed flights; of limits binding in as many, the one the failed flights
        # are at longest beyond the passing flights
        top = max(share, key=lambda t: (share[t], excess[t])) if share else None
        binds = "none" if bad else "-"
        if bad and share[top] > 0:
            binds = f"{top} ({share[top]} of {len(bad)}; passing: " + (f"{passing[top]})" if passing[top] else "none pass)")
        lines.append(f"| `{c}` | {len(mine)} | {len(bad)} | {faults}{cause} | " + " | ".join(cells) + f" | {binds} |")
    return "\n".join(lines)


def losses_cmd(a):
    text = (losses_table(a.rows) + f"\n\nComputed by `scripts/campaign.sh` (`campaign_doc.py losses`) from the rows of "
            f"shard {a.shard} of `{os.path.basename(a.spec)}` flown at commit {a.commit}; a flight's time at a limit is "
            f"over the whole flight, its start included (a faulted flight's up to its fault), so a limit that binds "
            f"in the passing flights' starts as well is not by itself the cause of a loss: the last column gives "
            f"the passing flights' median beside it.")
    if not a.doc:
        print(text)
        return 0
    doc = open(a.doc).read()
    if LOSSES_BEGIN not in doc or LOSSES_END not in doc:
        print(f"campaign_doc.py: error: {a.doc} has no {LOSSES_BEGIN} ... {LOSSES_END} block", file=sys.stderr)
        return 2
    doc = re.sub(re.escape(LOSSES_BEGIN) + ".*?" + re.escape(LOSSES_END), lambda _: f"{LOSSES_BEGIN}\n{text}\n{LOSSES_END}",
                 doc, flags=re.S)
    open(a.doc, "w").write(doc)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    for k in ("--campaign", "--spec", "--rows", "--stats"):
        r.add_argument(k, required=True)
    r.add_argument("--threads", type=int, default=2)
    r.add_argument("--shard", default="1/1")
    r.add_argument("--resume", action="store_true", help="finish an interrupted rows file")
    s = sub.add_parser("splice")
    for k in ("--doc", "--table", "--stats", "--commit"):
        s.add_argument(k, required=True)
    lm = sub.add_parser("limits")
    for k in ("--campaign", "--spec", "--out-dir", "--commit"):
        lm.add_argument(k, required=True)
    lm.add_argument("--doc", help="splice the table into this document (else it is printed)")
    lm.add_argument("--threads", type=int, default=2)
    lm.add_argument("--shard", default="1/1")
    ls = sub.add_parser("losses")
    for k in ("--rows", "--spec", "--shard", "--commit"):
        ls.add_argument(k, required=True)
    ls.add_argument("--doc", help="splice the table into this document (else it is printed)")
    a = ap.parse_args()
    return {"run": run, "splice": splice, "limits": limits_cmd, "losses": losses_cmd}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
