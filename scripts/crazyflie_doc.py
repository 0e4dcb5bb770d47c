#!/usr/bin/env python3
"""The Crazyflie comparison of docs/crazyflie.md ("The comparison"), from flights: every controller of the
firmware (cf-pid, cf-mellinger, cf-indi, cf-brescianini, cf-lee) and every bioquad pair in the firmware's
controller slot (cf-oot-<pair>), all through the same stabilizer loop, on the four Crazyflie scenarios
clean and under the Crazyflie campaign (examples/campaigns/crazyflie.toml); bioquad's pairs also on the two
helices at the firmware PID's tilt limit, beside their own.

Usage:
    python3 scripts/crazyflie_doc.py --sim BUILD/apps/bioquad_sim --campaign BUILD/apps/bioquad_campaign
                                     [--jobs N] [--rows ROWS.csv] [--doc docs/crazyflie.md]
                                     [--figures docs/figures]

Flies the clean runs (bioquad_sim --summary), the campaign (bioquad_campaign, unless --rows names its
rows file already flown), reads the M4F cost per call from the doc's own crazyflie-m4f block (written by
scripts/crazyflie_m4f.sh), and replaces the block between <!-- crazyflie-comparison:begin --> and
<!-- crazyflie-comparison:end --> of the doc, with the figures in docs/figures/crazyflie_*.png. Every
number and verdict of the block is computed here from those flights. Bad input: one line, exit 2.
"""
import argparse
import math
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import campaign_report  # noqa: E402  (scripts/campaign_report.py: the rows reader)
import limits  # noqa: E402  (scripts/limits.py: a pair's limits table)
import plot  # noqa: E402  (scripts/plot.py: figure style)
import summary_json  # noqa: E402  (scripts/summary_json.py)

plt = plot.plt
ROOT = Path(__file__).resolve().parent.parent
CAMPAIGN = ROOT / "examples" / "campaigns" / "crazyflie.toml"
BEGIN, END = "<!-- crazyflie-comparison:begin -->", "<!-- crazyflie-comparison:end -->"
M4F_BEGIN, M4F_END = "<!-- crazyflie-m4f:begin -->", "<!-- crazyflie-m4f:end -->"
FIRMWARE = ["cf-pid", "cf-mellinger", "cf-indi", "cf-brescianini", "cf-lee"]
# (scenario, the metric of its tracking, its title): the helices after the transient (t >= 20 s, the
# metrics' own), the step and the figure-eight over the whole flight (they have no long transient).
SCENARIOS = [
    ("crazyflie_helix", "rms_position_error_after_transient_m", "helix"),
    ("crazyflie_disturbed", "rms_position_error_after_transient_m", "disturbed helix"),
    ("crazyflie_hover_step", "rms_position_error_m", "hover step"),
    ("crazyflie_figure_eight", "rms_position_error_m", "figure-eight"),
]
LENGTH_SCALE = 1 / 8  # crazyflie_scaling().length: [P]'s 8 m helix radius to the Crazyflie's 1 m
# [P]'s claims as docs/results.md checks them, with its thresholds, lengths carried by LENGTH_SCALE
TRACKING_RMS_M = 0.5 * LENGTH_SCALE  # claim d's "keeps tracking" (0.5 m on [P]'s vehicle)
TILT_MAX_RAD = 1.2  # claim e's bound on the peak tilt
BOUNDED_RMS_M = 1.0  # claim e's "bounded" on the Crazyflie: an RMS error below the 1 m helix radius
# The firmware PID's attitude command limit: PID_VEL_ROLL_MAX = PID_VEL_PITCH_MAX = 20 deg
# (platform_defaults_cf2.h) times rpLimitOverhead = 1.10 (position_controller_pid.c), per axis. bioquad's
# pairs fly the two helices again with it as their tilt limit (a cone: at most the PID's per-axis box).
PID_TILT_DEG = 20.0 * 1.10
BOTH_WAYS = ["crazyflie_helix", "crazyflie_disturbed"]


class InputError(Exception):
    pass


def pair_names(sim):
    text = subprocess.run([str(sim), "--list"], capture_output=True, text=True, check=True).stdout
    if "cf-mellinger" not in text:
        raise InputError(f"{sim} has no Crazyflie controllers: configure with the firmware (docs/crazyflie.md)")
    return text.split("controllers:\n", 1)[1].split()


def fly(sim, work, scenario, controller, tilt_rad=None):
    out = work / f"{scenario}-{controller}{'' if tilt_rad is None else '-tilt'}.json"
    cmd = [str(sim), "--scenario", scenario, "--controller", controller, "--quiet", "--summary", str(out)]
    if tilt_rad is not None:  # the pair's own tilt limit key (scripts/limits.py), set to the PID's
        pair = controller.removeprefix("cf-oot-")
        cmd += ["--set", f"controller.{limits.own_table(pair)}.max_tilt_rad={tilt_rad!r}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 3, 4):  # 3, 4: the run started and ended in a fault (docs/simulator.md)
        raise InputError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()}")
    return summary_json.read_summary(out)


def fmt(x, digits=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def mm(x):
    return "-" if x is None or not math.isfinite(x) else f"{1000 * x:.3g}"


def tracked(run, metric):
    """The run's tracking figure, or None when it faulted."""
    if run["status"] != "complete":
        return None
    return run["metrics"][metric]


def m4f_costs(doc_text):
    """controller -> mean instructions per call, from the doc's crazyflie-m4f table."""
    if M4F_BEGIN not in doc_text:
        raise InputError("the doc has no crazyflie-m4f block (scripts/crazyflie_m4f.sh writes it)")
    block = doc_text.split(M4F_BEGIN, 1)[1].split(M4F_END, 1)[0]
    costs = {}
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 6 and cells[0].startswith("`cf-"):
            costs[cells[0].strip("`")] = int(cells[4])
    return costs


def campaign_stats(rows_path, controllers):
    meta, header, rows = campaign_report.load_rows(rows_path)
    ci, si, pi = header.index("controller"), header.index("status"), header.index("pass")
    out = {}
    for name in controllers:
        mine = [r for r in rows if r[ci] == name]
        if not mine:
            raise InputError(f"{rows_path}: no rows of {name}")
        def col(key):
            return campaign_report.column(header, rows, key, mine)
        rms = col("rms_position_error_after_transient_m")
        done = [r[si] == "complete" for r in mine]
        ok = [r[pi] == "true" for r in mine]
        finite = [x for x, d in zip(rms, done) if d and math.isfinite(x)]
        lim = [x for x, d in zip(col("time_at_rotor_limits_s"), done) if d]
        tv = [x for x, d in zip(col("torque_total_variation_Nmps"), done) if d]
        med = lambda v: float(campaign_report.np.median(v)) if v else None  # noqa: E731
        out[name] = {
            "flights": len(mine), "pass": sum(ok), "faults": sum(1 for r in mine if r[si] == "fault"),
            "median_rms": med(finite), "max_rms": max(finite) if finite else None,
            "median_limits": med(lim), "median_tv": med(tv),
        }
    return meta, out


def figure_clean(clean, names, out):
    fig, axes = plt.subplots(1, len(SCENARIOS), figsize=(15, 0.28 * len(names) + 1.5), sharey=True)
    y = list(range(len(names)))
    for ax, (scenario, metric, title) in zip(axes, SCENARIOS):
        values = [tracked(clean[(scenario, n)], metric) for n in names]
        colors = ["tab:orange" if n in FIRMWARE else "tab:blue" for n in names]
        ax.barh(y, [1000 * v if v else 0 for v in values], color=colors)
        for yi, v in zip(y, values):
            if v is None:
                ax.text(0.02, yi, "fault", va="center", fontsize=7, color="tab:red", transform=ax.get_yaxis_transform())
        ax.set_xscale("log")
        ax.set_title(f"{title}: {metric.replace('_m', '').replace('_', ' ')}", fontsize=8)
        ax.set_xlabel("[mm]")
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(names, fontsize=7)
    axes[0].invert_yaxis()
    fig.suptitle("Crazyflie scenarios, clean: the firmware's controllers (orange) and bioquad's pairs in its slot (blue)",
                 fontsize=9)
    fig.tight_layout()
    path = out / "crazyflie_clean_rms.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_campaign(stats, names, out):
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 0.28 * len(names) + 1.5), sharey=True)
    y = list(range(len(names)))
    colors = ["tab:orange" if n in FIRMWARE else "tab:blue" for n in names]
    a.barh(y, [100 * stats[n]["pass"] / stats[n]["flights"] for n in names], color=colors)
    a.set_xlabel("pass rate [%]")
    a.set_xlim(0, 100)
    b.barh(y, [1000 * (stats[n]["median_rms"] or 0) for n in names], color=colors)
    b.set_xscale("log")
    b.set_xlabel("median RMS error after the transient, completed flights [mm]")
    b.axvline(125, color="k", lw=0.8, ls="--")
    a.set_yticks(y)
    a.set_yticklabels(names, fontsize=7)
    a.invert_yaxis()
    fig.suptitle("The Crazyflie campaign (examples/campaigns/crazyflie.toml); dashed: the pass bound 125 mm", fontsize=9)
    fig.tight_layout()
    path = out / "crazyflie_campaign.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def claims(clean, pairs):
    """[P]'s claims (a)-(e) as docs/results.md checks them, on the Crazyflie through the firmware's slot."""
    helix = {p: clean[("crazyflie_helix", "cf-oot-" + p)] for p in pairs}
    dist = {p: clean[("crazyflie_disturbed", "cf-oot-" + p)] for p in pairs}
    done = lambda r: r["status"] == "complete"  # noqa: E731
    cb = [p for p in pairs if p.startswith("cb-") and p != "cb-lee" and done(helix[p])]
    bb = [p for p in pairs if p.startswith("bb-") and p != "bb-lee" and done(helix[p])]
    lines = []

    jump = lambda p: helix[p]["metrics"]["max_velocity_command_jump_mps"]  # noqa: E731
    a = min(jump(p) for p in cb) > 5 * max(jump(p) for p in bb)
    lines.append(f"- **(a) CB's velocity command jumps at t = 0, BB's does not: {'holds' if a else 'does not hold'}.** "
                 f"Largest jump at least {fmt(min(jump(p) for p in cb))} m/s for every CB pair that completes the helix, "
                 f"at most {fmt(max(jump(p) for p in bb))} m/s for every BB pair (rule: 5 times).")

    first = lambda p: helix[p]["metrics"]["first_within_radius_s"]  # noqa: E731
    cb_t = [first(p) for p in cb if first(p) is not None]
    bb_t = [first(p) for p in bb if first(p) is not None]
    b = bool(cb_t) and bool(bb_t) and max(cb_t) < min(bb_t)
    lines.append(f"- **(b) CB reaches the trajectory sooner than BB: {'holds' if b else 'does not hold'}.** Every CB pair "
                 f"is first within 0.1 m (the metrics' radius, not scaled: a tenth of the Crazyflie's helix radius) of the helix by {fmt(max(cb_t) if cb_t else None)} s, no BB pair before "
                 f"{fmt(min(bb_t) if bb_t else None)} s.")

    tv = lambda p: helix[p]["metrics"]["torque_total_variation_Nmps"] if done(helix[p]) else None  # noqa: E731
    c_parts, smc_chatters, sat_partly = [], True, True
    for outer in ("cb", "bb"):
        smc, sat, smooth = tv(f"{outer}-smc"), tv(f"{outer}-sat"), tv(f"{outer}-fbsmc")
        if None in (smc, sat, smooth):
            smc_chatters = False
            c_parts.append(f"{outer}: a pair faulted")
            continue
        smc_chatters = smc_chatters and smc >= 10 * smooth
        sat_partly = sat_partly and sat >= 2 * smooth
        c_parts.append(f"{outer}: SMC/FBSMC {fmt(smc / smooth)}, SAT/FBSMC {fmt(sat / smooth)}")
    c = "holds" if smc_chatters and sat_partly else "partly holds" if smc_chatters else "does not hold"
    lines.append(f"- **(c) SMC's torque chatters, SAT's partly, BSMC's not: {c}** "
                 f"(the literal BSMC cannot fly at the firmware's 1 kHz, so its firmware-rate variant FBSMC stands for "
                 f"it; rule as on [P]'s vehicle: a law chatters at 10 times FBSMC's torque total variation, partly at 2 "
                 f"times; partly holds when SMC chatters and SAT does not). {'; '.join(c_parts)}.")

    d_run, u_run = dist["bb-fbsmc"], helix["bb-fbsmc"]
    keeps = done(d_run) and d_run["metrics"]["rms_position_error_after_transient_m"] < TRACKING_RMS_M
    smooth = done(d_run) and d_run["metrics"]["torque_total_variation_Nmps"] < 10 * u_run["metrics"]["torque_total_variation_Nmps"]
    verdict = "holds" if keeps and smooth else "partly holds" if keeps or smooth else "does not hold"
    lines.append(f"- **(d) Under the disturbance BB+BSMC keeps tracking with smooth commands: {verdict}** (`bb-fbsmc`; "
                 f"rule: RMS after the transient below 0.5 m x 1/8 = {fmt(TRACKING_RMS_M)} m, torque total variation "
                 f"below 10 times the undisturbed). RMS after the transient "
                 f"{mm(d_run['metrics']['rms_position_error_after_transient_m'])} mm disturbed, "
                 f"{mm(u_run['metrics']['rms_position_error_after_transient_m'])} mm undisturbed; torque total variation "
                 f"{fmt(d_run['metrics']['torque_total_variation_Nmps'])} against "
                 f"{fmt(u_run['metrics']['torque_total_variation_Nmps'])} N m/s.")

    literal = [p for p in pairs if p.split("-")[0] in ("cb", "bb") and p.split("-")[-1] in ("smc", "sat", "bsmc", "fbsmc")]
    serve = [p for p in literal if done(helix[p]) and done(dist[p])
             and max(helix[p]["metrics"]["peak_tilt_rad"], dist[p]["metrics"]["peak_tilt_rad"]) < TILT_MAX_RAD
             and max(helix[p]["metrics"]["rms_position_error_m"], dist[p]["metrics"]["rms_position_error_m"]) < BOUNDED_RMS_M]
    failing = [p for p in literal if p not in serve]
    e = not failing
    lines.append(f"- **(e) The same gains serve both scenarios: {'holds' if e else 'does not hold'}** (rule: every one of "
                 f"[P]'s pairs completes both helices with the preset's gains, peak tilt under {TILT_MAX_RAD} rad and, "
                 f"since these scenarios have no safety limits to end a flight that drifts off, an RMS error below the "
                 f"helix radius, {BOUNDED_RMS_M:g} m: stable and bounded). "
                 + ("Every one does." if e else f"Not: {', '.join('`' + p + '`' for p in failing)}"
                    + (" (the literal BSMC's rate loop is unstable at the firmware's 1 kHz, paper-notes C11)"
                       if any(p.endswith("-bsmc") for p in failing) else "") + "."))
    return lines


def both_ways(clean, tilted, pairs):
    """bioquad's pairs on the two helices at their own tilt limit and at the firmware PID's, beside cf-pid."""
    def err(run, metric="rms_position_error_after_transient_m"):
        return tracked(run, metric)

    def score(runs):  # geometric mean of the two helices; a fault counts as 1 m
        v = [x if x is not None else 1.0 for x in runs]
        return math.exp(sum(math.log(max(x, 1e-9)) for x in v) / len(v))

    names = ["cf-oot-" + p for p in pairs]
    own = {n: score([err(clean[(s, n)]) for s in BOTH_WAYS]) for n in names}
    low = {n: score([err(tilted[(s, n)]) for s in BOTH_WAYS]) for n in names}
    pid = score([err(clean[(s, "cf-pid")]) for s in BOTH_WAYS])
    out = ["### bioquad's pairs at the firmware PID's tilt limit", ""]
    out.append(f"`cf-pid` limits its roll and pitch commands to {PID_TILT_DEG:.0f} deg each (`PID_VEL_ROLL_MAX`, "
               f"`PID_VEL_PITCH_MAX` times `rpLimitOverhead`); bioquad's pairs tilt up to their own limit (60 deg; "
               f"45 deg for the `px4` pairs). Both ways, on the two helices: RMS error after the transient [mm] at "
               f"the pair's own tilt limit and at {PID_TILT_DEG:.0f} deg, and the time at that limit [s] on the "
               f"disturbed helix; `-` a fault.")
    out += ["", f"| controller | helix, own | helix, {PID_TILT_DEG:.0f} deg | disturbed, own | disturbed, "
            f"{PID_TILT_DEG:.0f} deg | at tilt limit, disturbed, {PID_TILT_DEG:.0f} deg |", "|---|---:|---:|---:|---:|---:|"]
    for n in sorted(names, key=lambda n: low[n]):
        cells = []
        for s in BOTH_WAYS:
            cells += [mm(err(clean[(s, n)]) if err(clean[(s, n)]) is not None else math.nan),
                      mm(err(tilted[(s, n)]) if err(tilted[(s, n)]) is not None else math.nan)]
        t = tilted[("crazyflie_disturbed", n)]["metrics"].get("time_at_tilt_limit_s")
        out.append(f"| `{n}` | " + " | ".join(cells) + f" | {fmt(t)} |")
    best_own, best_low = min(names, key=lambda n: own[n]), min(names, key=lambda n: low[n])
    moved = sorted(names, key=lambda n: low[n] / own[n])[-1]
    out += ["", f"By the geometric mean of the two helices, `cf-pid` gives {mm(pid)} mm; the best pair at its own "
            f"limit `{best_own}` {mm(own[best_own])} mm, the best at {PID_TILT_DEG:.0f} deg `{best_low}` "
            f"{mm(low[best_low])} mm. The limit moves `{moved}` most: {mm(own[moved])} mm to {mm(low[moved])} mm.", ""]
    return out


def render(clean, stats, costs, names, pairs, meta, wall_s, figs, tilted):
    def score(n):  # geometric mean of the four scenarios' tracking; a fault counts as 1 m
        v = [tracked(clean[(s, n)], m) for s, m, _ in SCENARIOS]
        return math.exp(sum(math.log(max(x if x is not None else 1.0, 1e-9)) for x in v) / len(v))
    clean_rank = sorted(names, key=score)
    camp_rank = sorted(names, key=lambda n: (-stats[n]["pass"], stats[n]["median_rms"] or math.inf))
    best_fw = min(FIRMWARE, key=score)
    best_bq = min([n for n in names if n not in FIRMWARE], key=score)
    cbest_fw = next(n for n in camp_rank if n in FIRMWARE)
    cbest_bq = next(n for n in camp_rank if n not in FIRMWARE)
    flights = stats[names[0]]["flights"]

    out = [BEGIN, "", "Generated by `scripts/crazyflie.sh` (`scripts/crazyflie_doc.py`) from the flights below; do not edit.", ""]
    out.append(f"Every controller here flies through the same loop: the firmware's stabilizer tick at 1 kHz, its "
               f"attitude (500 Hz) and position (100 Hz) divisions, its power distribution, motor cap and thrust map, "
               f"on the `crazyflie` vehicle. The firmware's controllers keep the firmware's gains and limits; bioquad's "
               f"{len(pairs)} pairs fly as `cf-oot-<pair>` with the gains of the rule above and their own limits in "
               f"angle and rate (60 deg tilt), at the same rotor limits; on the two helices they fly again at the "
               f"firmware PID's tilt limit (below).")
    out += ["", "### Clean: the four Crazyflie scenarios", ""]
    out.append("RMS position error [mm]: after the transient (t >= 20 s) on the helices, over the whole flight on the "
               "step and the figure-eight; `-` a fault. Torque total variation [N m/s] and time at the rotor limits [s] "
               "on the helix; M4F: mean instructions per call, measured for three controllers (table above).")
    out += ["", "| controller | helix | disturbed helix | hover step | figure-eight | torque TV, helix | at rotor limits, helix | "
            "at rotor limits, disturbed | M4F instr./call |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for n in clean_rank:
        row = [mm(tracked(clean[(s, n)], m) if tracked(clean[(s, n)], m) is not None else math.nan) for s, m, _ in SCENARIOS]
        h, d = clean[("crazyflie_helix", n)]["metrics"], clean[("crazyflie_disturbed", n)]["metrics"]
        out.append(f"| `{n}` | " + " | ".join(row) + f" | {fmt(h['torque_total_variation_Nmps'])} | "
                   f"{fmt(h['time_at_rotor_limits_s'])} | {fmt(d['time_at_rotor_limits_s'])} | "
                   f"{costs.get(n, '-')} |")
    out += ["", f"![clean](figures/{figs[0].name})", ""]
    out += ["### Under the campaign", ""]
    out.append(f"`examples/campaigns/crazyflie.toml`: {flights} flights per controller of "
               f"`crazyflie_gusty.toml` (the disturbed helix's first staircase step and a gust, 30 s, on bioquad's "
               f"estimator with the IMU at 1 kHz and motion capture at 100 Hz), each drawing the plant's mass "
               f"(+-20 %), the motor time constant (10 to 40 ms), the gust (+-0.03 N per axis), the motion-capture "
               f"noise (0 to 3 mm) and latency (0 to 30 ms); {len(names)} controllers, {flights * len(names)} flights"
               + (f", {wall_s:.0f} s on two shared cores here" if wall_s is not None else "") + ". A flight passes when it completes with an RMS error after the "
               f"transient below 0.125 m. Campaign fingerprint `{meta.get('fingerprint', '?')}`.")
    out += ["", "| controller | pass | faults | median RMS after transient [mm] | max [mm] | median at rotor limits [s] | "
            "median torque TV [N m/s] |", "|---|---:|---:|---:|---:|---:|---:|"]
    for n in camp_rank:
        s = stats[n]
        out.append(f"| `{n}` | {s['pass']}/{s['flights']} | {s['faults']} | {mm(s['median_rms'] if s['median_rms'] is not None else math.nan)} | "
                   f"{mm(s['max_rms'] if s['max_rms'] is not None else math.nan)} | {fmt(s['median_limits'])} | {fmt(s['median_tv'])} |")
    out += ["", f"![campaign](figures/{figs[1].name})", ""]
    out += both_ways(clean, tilted, pairs)

    out += ["### Which controller wins on the Crazyflie", ""]
    sf, sb = score(best_fw), score(best_bq)
    lead = (best_bq, best_fw, sf / sb) if sb < sf else (best_fw, best_bq, sb / sf)
    out.append(f"Clean, by the geometric mean of the four scenarios' errors, `{clean_rank[0]}` ranks first; the best "
               f"of the firmware's is `{best_fw}` ({mm(sf)} mm), the best bioquad pair in its slot `{best_bq}` "
               f"({mm(sb)} mm): `{lead[0]}` leads `{lead[1]}` by a factor of {lead[2]:.2g}.")
    fw, bq = stats[cbest_fw], stats[cbest_bq]
    out.append("")
    out.append(f"Under the campaign, `{camp_rank[0]}` ranks first (pass rate, then median error). The best of the "
               f"firmware's is `{cbest_fw}`: {fw['pass']}/{fw['flights']} passed, median {mm(fw['median_rms'] or math.nan)} mm; "
               f"the best bioquad pair `{cbest_bq}`: {bq['pass']}/{bq['flights']}, median {mm(bq['median_rms'] or math.nan)} mm. "
               + (f"`{cbest_bq}`'s median error is {bq['median_rms'] / fw['median_rms']:.2g} times `{cbest_fw}`'s. "
                  if fw["median_rms"] and bq["median_rms"] and fw["median_rms"] < bq["median_rms"] else
                  f"`{cbest_fw}`'s median error is {fw['median_rms'] / bq['median_rms']:.2g} times `{cbest_bq}`'s. "
                  if fw["median_rms"] and bq["median_rms"] else "")
               + f"With {flights} flights per controller a pass rate moves in steps of {100 / flights:.1f} %: differences of "
               f"one or two flights are not a ranking.")
    leaders = [n for n in ("cf-oot-bbi-fbsmc", "cf-oot-bbi-lee") if n in stats]
    out.append("")
    out.append("The pairs that lead the robustness campaign on [P]'s vehicle (`docs/campaign.md`) here: " + "; ".join(
        f"`{n}` {stats[n]['pass']}/{stats[n]['flights']} passed, median {fmt(stats[n]['median_limits'])} s at the rotor "
        f"limits" for n in leaders) + ".")
    out += ["", "### [P]'s claims on the Crazyflie, inside its flight code", ""]
    out.append("Checked as `docs/results.md` checks them on [P]'s vehicle, with its rules and its lengths carried by "
               "1/8, on the clean helix and disturbed helix flown as `cf-oot-<pair>`:")
    out.append("")
    out += claims(clean, pairs)
    out += ["", END]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim", required=True)
    ap.add_argument("--campaign", required=True)
    ap.add_argument("--rows", help="the campaign's rows file, already flown (default: fly it)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--doc", default=str(ROOT / "docs" / "crazyflie.md"))
    ap.add_argument("--figures", default=str(ROOT / "docs" / "figures"))
    a = ap.parse_args()
    try:
        doc = Path(a.doc)
        text = doc.read_text()
        if BEGIN not in text or END not in text:
            raise InputError(f"{doc} has no {BEGIN} ... {END} block")
        costs = m4f_costs(text)
        pairs = pair_names(a.sim)
        names = FIRMWARE + ["cf-oot-" + p for p in pairs]
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            jobs = [(s, n) for s, _, _ in SCENARIOS for n in names]
            with ThreadPoolExecutor(max_workers=a.jobs) as pool:
                results = list(pool.map(lambda j: fly(a.sim, work, *j), jobs))
            clean = dict(zip(jobs, results))
            tilt_jobs = [(s, "cf-oot-" + p) for s in BOTH_WAYS for p in pairs]
            with ThreadPoolExecutor(max_workers=a.jobs) as pool:
                tilt_results = list(pool.map(lambda j: fly(a.sim, work, *j, math.radians(PID_TILT_DEG)), tilt_jobs))
            tilted = dict(zip(tilt_jobs, tilt_results))
            rows = Path(a.rows) if a.rows else work / "campaign.csv"
            t0 = time.monotonic()
            if not a.rows:
                subprocess.run([a.campaign, str(CAMPAIGN), "--out", str(rows), "--threads", str(a.jobs), "--quiet"],
                               check=True)
            wall = None if a.rows else time.monotonic() - t0
            meta, stats = campaign_stats(rows, names)
        figures = Path(a.figures)
        figs = [figure_clean(clean, names, figures), figure_campaign(stats, names, figures)]
        block = render(clean, stats, costs, names, pairs, meta, wall, figs, tilted)
        head, rest = text.split(BEGIN, 1)
        doc.write_text(head + block + rest.split(END, 1)[1])
        print(f"crazyflie_doc: wrote {doc} and {', '.join(str(f) for f in figs)}")
    except (InputError, plot.InputError, subprocess.CalledProcessError) as e:
        print(f"crazyflie_doc: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
