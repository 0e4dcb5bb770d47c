#!/usr/bin/env python3
"""Reproduce [P] Sec. 4 with bioquad_sim and write docs/results.md with its figures.

Usage:
    python3 scripts/reproduce.py [--sim PATH] [--work DIR] [--docs DIR] [--jobs N]

Runs every controller pair of [P] on both scenarios at the paper preset's rate, the firmware-rate
pairs at 500 Hz and 1 kHz, a control-rate sweep of every attitude law, and every pair of
`bioquad_sim --list`: each at its own limits, the baselines whose limits differ from the common set also
at the common limits (scripts/limits.py), and each disturbed flight cut at the staircase's steps so that
the time at each limit is known per step. Each of [P]'s claims is
then checked against those figures, and the verdicts are written into DIR/results.md with the PNG
figures in DIR/figures/. scripts/reproduce.sh builds the simulator first and calls this script.
"""
import argparse
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
import tomllib

sys.path.insert(0, str(Path(__file__).resolve().parent))
import limits  # noqa: E402  (scripts/limits.py: the common limits and each baseline's own)
import summary_json  # noqa: E402  (scripts/summary_json.py: a run's summary, non-finite metrics as floats)

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
LITERAL = ["cb-smc", "cb-sat", "cb-bsmc", "bb-smc", "bb-sat", "bb-bsmc"]
FIRMWARE = ["cb-fbsmc", "bb-fbsmc"]
SCENARIOS = ["undisturbed", "disturbed"]
PAPER_RATE_HZ = 10000
FIRMWARE_RATES_HZ = [500, 1000]
SWEEP_LAWS = ["bb-smc", "bb-sat", "bb-bsmc", "bb-fbsmc"]
SWEEP_RATES_HZ = [100, 250, 500, 1000, 2000, 3000, 4000, 5000, 10000, 20000]
SWEEP_DURATION_S = 40.0
SWEEP_STABLE_RMS_M = 0.5  # RMS after the 20 s transient below this, and a complete run: "tracks"
ZOOM_PAIRS = ["bb-smc", "bb-sat", "bb-bsmc"]
MISMATCH = {"heavier": 1.2, "lighter": 0.8}  # plant mass and inertia over the controller's model
# Seeded Gaussian sensor noise, sigma per axis: a motion-capture position fix and a MEMS gyroscope
# (examples/scenarios/noise.toml).
NOISE_SIGMA = {"position_m": (0.01, "m"), "velocity_mps": (0.02, "m/s"), "attitude_rad": (0.005, "rad"),
               "rate_radps": (0.01, "rad/s")}
NOISE_TOML = "\n[noise]  # added by scripts/reproduce.py\nseed = 1\n" + "".join(
    f"{k} = [{s!r}, {s!r}, {s!r}]\n" for k, (s, _) in NOISE_SIGMA.items())
VARIANTS = {
    "heavier": f"plant mass and inertia +{(MISMATCH['heavier'] - 1) * 100:.0f} % over the controller's model ([P] Table 1)",
    "lighter": f"plant mass and inertia -{(1 - MISMATCH['lighter']) * 100:.0f} % under the controller's model",
    "noise": "seeded sensor noise, sigma per axis: " + ", ".join(
        f"{k.split('_')[0]} {s:g} {unit}" for k, (s, unit) in NOISE_SIGMA.items()),
}
ZOOM_DURATION_S = 2.0
CSV_LOG_RATE_HZ = 100
# Verdict rules (written next to each verdict in results.md):
JUMP_FACTOR = 5        # claim a: CB's largest v_c jump exceeds this many times BB's largest
CHATTER_RATIO = 10     # claim c: torque TV at least this many times BSMC's (same position law): "chatters"
PARTLY_RATIO = 2       # claim c: between PARTLY_RATIO and CHATTER_RATIO times BSMC's: "partly chatters"
SMOOTH_RATIO = 10      # claim d: disturbed torque TV below this many times the undisturbed one: "smooth"
NOISE_LOW_PASS = 10    # noise: BB's v_c TV below CB's over this factor, BSMC's torque TV below SMC's over it
FIRMWARE_RMS_RATIO = 1.5  # fbsmc target: RMS within this factor of the best literal pair
TILT_BOUND_RAD = 1.2   # claim e: peak tilt below this
FW_RATE_HZ = 1000      # the firmware preset's rate, at which fbsmc is compared

AFTER_TRANSIENT = ("rms_position_error_after_transient_m", "max_position_error_after_transient_m")


def read_summary(path):
    """A run's summary JSON; a metric that is infinite or NaN (the strings "inf", "-inf", "nan") as a float.
    A flight the scenario's safety limits ended before 20 s has diverged (docs/scenarios.md): its errors
    after 20 s count as infinite, so that it loses every comparison."""
    summary = summary_json.read_summary(path)
    if summary["status"] == "fault":
        for k in AFTER_TRANSIENT:
            if summary["metrics"].get(k) is None:
                summary["metrics"][k] = float("inf")
    return summary


def vec_norm(v):
    return sum(x * x for x in v) ** 0.5


def derived(p):
    """The quantities the prose quotes, computed from a dumped scenario (the preset actually run)."""
    ref, pos, rate, veh = p["reference"], p["controller"]["position"], p["controller"]["rate"], p["vehicle"]
    r, w, c = ref["radius_m"], ref["angular_rate_radps"], ref["climb_rate_mps"]
    import math
    p_d0 = [r * math.sin(0.0), r * math.sin(math.pi / 2), ref["z0_m"]]
    v_d0 = [r * w * math.cos(0.0), r * w * math.cos(math.pi / 2), c]
    e_P0 = [a - b for a, b in zip(p_d0, p["initial_state"]["p_W"])]
    kP, BP = pos["k_P"], pos["position_filter"]["B"]
    I, B_S = veh["inertia_kgm2"][0], rate["bsmc"]["filter"]["B"][0]
    return {
        "v_d0": vec_norm(v_d0),
        "kP_eP0": vec_norm([k * e for k, e in zip(kP, e_P0)]),
        "kP_BP": vec_norm([k * b for k, b in zip(kP, BP)]),
        "kP_BP_axis": max(k * b for k, b in zip(kP, BP)),
        "h_max_s": 2 * I / B_S,             # C11: E_S(k+1) ~ E_S(k) (1 - h B_S / I) stable for h < 2 I / B_S
        "rate_min_hz": B_S / (2 * I),
        "ring_rate_hz": B_S / I,            # rings once h > I / B_S
        "BS_over_I": B_S / I,
        "ks_sat_over_I": rate["sat"]["k_s"][0] / I,
        "tau_P_s": 1 / pos["position_filter"]["A"][0],
        "kV_BV_z": pos["k_V"][2] * pos["velocity_filter"]["B"][2],
        "control_rate_hz": p["control_rate_hz"],
    }


def variant_scenario(sim, work, scenario, variant):
    """Write the built-in `scenario` with `variant` applied as a scenario file; returns its path."""
    text = subprocess.run([str(sim), "--dump-scenario", scenario], capture_output=True, text=True, check=True).stdout
    text = text.replace(f'name = "{scenario}"', f'name = "{scenario}-{variant}"', 1)
    if variant in MISMATCH:
        vehicle = tomllib.loads(text)["vehicle"]
        f = MISMATCH[variant]
        scaled = lambda key, v: f"{key} = {v!r}"
        # The first mass_kg / inertia_kgm2 lines are the [vehicle] table's, i.e. the plant's.
        text = re.sub(r"^mass_kg = .*$", scaled("mass_kg", vehicle["mass_kg"] * f), text, count=1, flags=re.M)
        text = re.sub(r"^inertia_kgm2 = .*$", scaled("inertia_kgm2", [i * f for i in vehicle["inertia_kgm2"]]),
                      text, count=1, flags=re.M)
        model = (f"[controller.model]  # added by scripts/reproduce.py: the controller keeps [P] Table 1\n"
                 f"mass_kg = {vehicle['mass_kg']!r}\ninertia_kgm2 = {vehicle['inertia_kgm2']!r}\n\n")
        text = text.replace("\n[controller]\n", "\n" + model + "[controller]\n", 1)
    else:
        text += NOISE_TOML
    path = work / f"{scenario}-{variant}.toml"
    path.write_text(text)
    return path


class Runner:
    def __init__(self, sim, work, reuse=False):
        self.sim, self.work, self.reuse = sim, work, reuse

    def __call__(self, scenario, controller, rate_hz, duration_s=None, csv=False, log_rate_hz=None, sets=(), tag=""):
        """Run one simulation; returns its summary dict (with 'csv' set to the CSV path or None).
        `scenario` is a built-in name or a scenario file; `sets` are `--set KEY=VALUE` settings, named by `tag`
        in the work folder's file names."""
        log_rate_hz = log_rate_hz or (CSV_LOG_RATE_HZ if csv else 10)
        stem = f"{Path(str(scenario)).stem}_{controller}_{rate_hz}" + (f"_{duration_s:g}s" if duration_s else "") + \
            f"_log{log_rate_hz}" + (f"_{tag}" if tag else "")
        summary = self.work / f"{stem}.json"
        cmd = [str(self.sim), "--scenario", scenario, "--controller", controller, "--rate", str(rate_hz),
               "--summary", str(summary), "--quiet", "--log-rate", str(log_rate_hz)]
        for kv in sets:
            cmd += ["--set", kv]
        if duration_s:
            cmd += ["--duration", str(duration_s)]
        if csv:
            cmd += ["--out", str(self.work / f"{stem}.csv")]
        fresh = self.reuse and summary.exists() and summary.stat().st_mtime > Path(self.sim).stat().st_mtime and \
            (not csv or (self.work / f"{stem}.csv").exists())
        if fresh:  # --reuse: a run of this very binary is already in the work folder
            return dict(read_summary(summary), csv=self.work / f"{stem}.csv" if csv else None)
        summary.unlink(missing_ok=True)
        done = subprocess.run(cmd, capture_output=True, text=True)
        if not summary.exists():
            sys.exit(f"reproduce.py: error: {' '.join(cmd)} wrote no summary (exit {done.returncode}): "
                     f"{done.stderr.strip()}")
        result = read_summary(summary)
        result["csv"] = self.work / f"{stem}.csv" if csv else None
        return result


def whole(x):
    """A rate or a large count, without exponent: 10000, 3600."""
    return f"{x:.0f}"


def fmt(x, digits=3):
    if x is None:
        return "never"
    if abs(x) >= 1e4 or (abs(x) < 1e-3 and x != 0):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


METRIC_COLUMNS = [  # (summary key, column title)
    ("rms_position_error_after_transient_m", "RMS err after 20 s [m]"),
    ("max_position_error_after_transient_m", "max err after 20 s [m]"),
    ("rms_position_error_m", "RMS err [m]"),
    ("first_within_radius_s", "first within 0.1 m [s]"),
    ("settled_within_radius_s", "settled within 0.1 m [s]"),
    ("max_velocity_command_jump_mps", "max v_c jump [m/s]"),
    ("peak_velocity_command_error_mps", "peak abs(v_c - v_ref) [m/s]"),
    ("peak_tilt_rad", "peak tilt [rad]"),
    ("velocity_command_total_variation_mps2", "v_c TV [m/s²]"),
    ("torque_total_variation_Nmps", "torque TV [N m/s]"),
    ("torque_reversals_per_s", "torque reversals [1/s]"),
    ("time_at_rotor_limits_s", "at rotor limits [s]"),
    ("time_at_tilt_limit_s", "at tilt limit [s]"),
]


def metrics_table(rows, limits_column=False):
    """rows: list of (label, summary) or, with limits_column, (label, limits text, summary). A markdown table
    of METRIC_COLUMNS."""
    extra = " limits |" if limits_column else ""
    head = "| pair |" + extra + " rate [Hz] | " + " | ".join(t for _, t in METRIC_COLUMNS) + " | status |"
    lines = [head, "|" + "---|" * (len(METRIC_COLUMNS) + 3 + limits_column)]
    for row in rows:
        label, s = row[0], row[-1]
        m = s["metrics"]
        lines.append(f"| `{label}` |" + (f" {row[1]} |" if limits_column else "") + f" {s['control_rate_hz']:g} | " +
                     " | ".join(cell(s, k) for k, _ in METRIC_COLUMNS) + f" | {status(s)} |")
    return "\n".join(lines)


def cell(s, key):
    """A metric of a table row: "—" where a faulted flight ended before it was defined (e.g. before 20 s)."""
    x = s["metrics"][key]
    return "—" if x is None and s["status"] == "fault" else fmt(x)


def status(s):
    """complete, or the fault's kind and time (the safety limits of docs/scenarios.md end a diverged flight)."""
    return f"fault ({s['fault_cause']}, {fmt(s['fault_t_s'])} s)" if s["status"] == "fault" else s["status"]


def plot(csvs, out_dir, prefix, only):
    cmd = [sys.executable, str(ROOT / "scripts" / "plot.py"), *map(str, csvs), "--out", str(out_dir),
           "--prefix", prefix, "--only", only]
    subprocess.run(cmd, check=True, capture_output=True)
    return [f"figures/{prefix}{name}.png" for name in only.split(",")]


def rate_study_figure(sweep, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for law in SWEEP_LAWS:
        pts = [(r, sweep[law, r]["metrics"]) for r in SWEEP_RATES_HZ]
        rms = [(r, m["rms_position_error_after_transient_m"]) for r, m in pts if sweep[law, r]["status"] != "fault"]
        axes[0].loglog([r for r, _ in rms], [max(x, 1e-4) for _, x in rms], "o-", label=law)  # faults left out
        axes[1].loglog([r for r, _ in pts], [max(m["torque_total_variation_Nmps"], 1e-6) for _, m in pts],
                       "o-", label=law)
    axes[0].axhline(SWEEP_STABLE_RMS_M, color="k", ls=":", lw=1)
    axes[0].set_ylabel("RMS position error after 20 s [m]")
    axes[1].set_ylabel("torque total variation [N m/s]")
    for ax in axes:
        ax.set_xlabel("control rate [Hz]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(f"Control-rate study, undisturbed helix, {SWEEP_DURATION_S:g} s")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def tracks(s):
    return s["status"] == "complete" and s["metrics"]["rms_position_error_after_transient_m"] < SWEEP_STABLE_RMS_M


def verdict(holds, partly=False):
    return "**holds**" if holds else ("**partly holds**" if partly else "**does not hold**")


def claims(main, fw, q):
    """The checks of [P]'s claims; returns markdown. q: derived() of the undisturbed scenario."""
    u = {c: main["undisturbed", c]["metrics"] for c in LITERAL}
    d = {c: main["disturbed", c]["metrics"] for c in LITERAL}
    cb, bb = [c for c in LITERAL if c.startswith("cb")], [c for c in LITERAL if c.startswith("bb")]
    out = []

    jump_cb = min(u[c]["max_velocity_command_jump_mps"] for c in cb)
    jump_bb = max(u[c]["max_velocity_command_jump_mps"] for c in bb)
    err_cb = min(u[c]["peak_velocity_command_error_mps"] for c in cb)
    err_bb = max(u[c]["peak_velocity_command_error_mps"] for c in bb)
    bb_is_feedforward = abs(jump_bb - q["v_d0"]) <= 0.01 * q["v_d0"]
    out.append(f"""### a. CB's velocity command jumps at t = 0, BB's does not: {verdict(jump_cb > JUMP_FACTOR * jump_bb)}

Rule: holds when CB's smallest largest-jump exceeds {JUMP_FACTOR} times BB's largest.

The largest step-to-step change of the velocity command (from the vehicle at rest) is at least
{fmt(jump_cb)} m/s for every CB pair, against at most {fmt(jump_bb)} m/s for every BB pair. """ +
        (f"""BB's jump is the helix's own initial velocity `|dP_d/dt(0)|` = {fmt(q['v_d0'])} m/s: its feedback
term `k_P E_P` starts at 0.""" if bb_is_feedforward else
         f"""The helix's own initial velocity `|dP_d/dt(0)|` is {fmt(q['v_d0'])} m/s.""") + f"""
The peak of `|v_c - v_ref|` is at least {fmt(err_cb)} m/s for CB (`|k_P e_P(0)|` = {fmt(q['kP_eP0'])} m/s
from the initial error) and at most {fmt(err_bb)} m/s for BB, which is bounded by `|k_P B_P|` =
{fmt(q['kP_BP'])} m/s ([P] Eq. 12): {"inside" if err_bb <= q['kP_BP'] else "**outside**"}.
""")

    first_cb = max(u[c]["first_within_radius_s"] or 1e9 for c in cb)
    first_bb = min(u[c]["first_within_radius_s"] or 1e9 for c in bb)
    out.append(f"""### b. CB reaches the trajectory sooner than BB: {verdict(first_cb < first_bb)}

Rule: holds when the latest CB pair is within 0.1 m of the reference before the earliest BB pair.

Undisturbed, every CB pair is first within 0.1 m of the reference by {fmt(first_cb)} s, and no BB pair is
before {fmt(first_bb)} s. BB's velocity command is capped at `k_P B_P` = {fmt(q['kP_BP_axis'])} m/s per axis
above the reference, so the initial gap of `|e_P(0)|` takes seconds to close.
""")

    tv = {c: u[c]["torque_total_variation_Nmps"] for c in LITERAL}
    rev = {c: u[c]["torque_reversals_per_s"] for c in LITERAL}
    def kind(p, law):  # claim c's classes, by the ratio to BSMC's torque TV with the same position law
        ratio = tv[f"{p}-{law}"] / tv[f"{p}-bsmc"]
        return "chatters" if ratio >= CHATTER_RATIO else "partly chatters" if ratio >= PARTLY_RATIO else "smooth"
    ordered = all(kind(p, "smc") == "chatters" for p in ("cb", "bb"))
    sat_partly = all(kind(p, "sat") == "partly chatters" for p in ("cb", "bb"))
    sat_kinds = sorted({kind(p, "sat") for p in ("cb", "bb")})
    ratios = ", ".join(f"{p}: SMC/BSMC {fmt(tv[f'{p}-smc'] / tv[f'{p}-bsmc'])}, SAT/BSMC "
                       f"{fmt(tv[f'{p}-sat'] / tv[f'{p}-bsmc'])}" for p in ("cb", "bb"))
    out.append(f"""### c. SMC's torque chatters, SAT's partly, BSMC's not: {verdict(ordered and sat_partly, ordered)}

Rule: a law "chatters" when its torque total variation is at least {CHATTER_RATIO} times BSMC's (same position
law), "partly chatters" from {PARTLY_RATIO} times, else it is as smooth as BSMC. Holds when SMC chatters and
SAT partly chatters for both position laws; partly holds when SMC chatters but SAT does not partly chatter.
Here SMC {"chatters" if ordered else "does **not** chatter"} and SAT is **{" / ".join(sat_kinds)}**.

Torque total variation per second, undisturbed ({ratios}):

| position law | SMC [N m/s] | SAT [N m/s] | BSMC [N m/s] | SMC reversals [1/s] | SAT reversals [1/s] | BSMC reversals [1/s] |
|---|---|---|---|---|---|---|
""" + "\n".join(f"| {p.upper()} | {fmt(tv[p + '-smc'])} | {fmt(tv[p + '-sat'])} | {fmt(tv[p + '-bsmc'])} | "
                f"{fmt(rev[p + '-smc'])} | {fmt(rev[p + '-sat'])} | {fmt(rev[p + '-bsmc'])} |" for p in ("cb", "bb")) +
        f"""

SMC's sign term flips its full `±k_s` almost every control step. SAT is {" / ".join(sat_kinds)} at
{whole(q['control_rate_hz'])} Hz by the rule above. In our reading, SAT's chattering depends only on `k_s` (not
given in [P], paper-notes C9). With `k_s` = {fmt(q['ks_sat_over_I'])} I, the linear zone of the relative-degree-0
loop has loop gain {fmt(q['ks_sat_over_I'])}{" and does not chatter" if q['ks_sat_over_I'] < 1 else ""}. With
`k_s > I` it would oscillate between its clamps at every rate. The "partly" of [P] Fig. 6b is therefore a
tuning outcome, not a property of the saturation function.
""")

    bsmc_u, bsmc_d = u["bb-bsmc"], d["bb-bsmc"]
    cb_best_d = min(d[c]["rms_position_error_after_transient_m"] for c in cb)
    smooth = bsmc_d["torque_total_variation_Nmps"] < SMOOTH_RATIO * bsmc_u["torque_total_variation_Nmps"]
    keeps = (main["disturbed", "bb-bsmc"]["status"] == "complete"
             and bsmc_d["rms_position_error_after_transient_m"] < SWEEP_STABLE_RMS_M)
    out.append(f"""### d. Under the disturbance BB+BSMC keeps tracking with smooth commands: {verdict(keeps and smooth, keeps or smooth)}

Rule: "keeps tracking" when the disturbed run completes with RMS error after 20 s below {SWEEP_STABLE_RMS_M} m (the
rate study's tracking rule); "smooth" when its torque total variation stays below {SMOOTH_RATIO} times the
undisturbed one. Holds when both, partly holds when one.

BB+BSMC completes the disturbed run {"with" if smooth else "**without**"} smooth commands: torque TV
{fmt(bsmc_d['torque_total_variation_Nmps'])} N m/s against {fmt(bsmc_u['torque_total_variation_Nmps'])} undisturbed,
and peak tilt {fmt(bsmc_d['peak_tilt_rad'])} rad. It {"keeps" if keeps else "does not keep"} tracking: its RMS error
after 20 s is {fmt(bsmc_u['rms_position_error_after_transient_m'])} m undisturbed and
{fmt(bsmc_d['rms_position_error_after_transient_m'])} m disturbed (max {fmt(bsmc_d['max_position_error_after_transient_m'])} m),
against {fmt(cb_best_d)} m for the best CB pair. Neither outer loop has integral action. Each step of the
staircase leaves a steady offset{", and BB's is the larger" if bsmc_d['rms_position_error_after_transient_m'] > cb_best_d else ""},
because a leaky shunting filter needs an error to hold `E_V` near `F/(m k_V)` (paper-notes, Findings).
""")

    every = all(main[s, c]["status"] == "complete" and main[s, c]["metrics"]["peak_tilt_rad"] < TILT_BOUND_RAD
                for s in SCENARIOS for c in LITERAL)
    out.append(f"""### e. The same gains serve both scenarios: {verdict(every)}

Rule: holds when every literal pair completes both scenarios with the one preset and peak tilt under {TILT_BOUND_RAD} rad.

Every pair runs both scenarios with the one `paper` preset (Table 2), to completion, with peak tilt under
{fmt(max(main[s, c]['metrics']['peak_tilt_rad'] for s in SCENARIOS for c in LITERAL))} rad. "Serve" here means stable and bounded""" +
        (""": claim d shows that the disturbed tracking error is large with those same gains.
""" if not keeps else ".\n"))
    return "\n".join(out)


def firmware_section(main, fw, q):
    d = {c: main["disturbed", c]["metrics"] for c in LITERAL}
    best_pair = min(LITERAL, key=lambda c: d[c]["rms_position_error_after_transient_m"])
    best = d[best_pair]["rms_position_error_after_transient_m"]
    bb_best = min(d[c]["rms_position_error_after_transient_m"] for c in LITERAL if c.startswith("bb"))
    rows = [(c, fw["disturbed", c, r]) for r in FIRMWARE_RATES_HZ for c in FIRMWARE]
    lines = []
    for c in FIRMWARE:
        m = fw["disturbed", c, FW_RATE_HZ]["metrics"]
        rms, tvv = m["rms_position_error_after_transient_m"], m["torque_total_variation_Nmps"]
        pos = c.split("-")[0]
        same_loop = bb_best if pos == "bb" else min(
            d[x]["rms_position_error_after_transient_m"] for x in LITERAL if x.startswith("cb"))
        literal_tv = d[f"{pos}-bsmc"]["torque_total_variation_Nmps"]
        lines.append(f"| `{c}` | {fmt(rms)} | {fmt(rms / best)} ({'met' if rms <= FIRMWARE_RMS_RATIO * best else 'not met'}) | "
                     f"{fmt(rms / same_loop)} | {fmt(tvv)} | {fmt(literal_tv)} "
                     f"({'met' if tvv <= literal_tv else 'not met'}) |")
    return f"""## The firmware-rate variant (paper-notes C14)

The literal rate loop of [P] is stable only above about {whole(q['rate_min_hz'])} Hz (rate study above). `fbsmc` removes the
torque-dependent `ė` from the surface, keeps [P]'s shunting filter as the bounded robust term, and adds
rate feedback to the equivalent control (`include/bioquad/attitude_control.hpp`; gains and reasons in
paper-notes C14). Disturbed scenario:

{metrics_table(rows)}

Target at {FW_RATE_HZ} Hz, disturbed: position RMS after the transient within {FIRMWARE_RMS_RATIO}× of the best literal-[P] result
at its own rate (`{best_pair}` at {PAPER_RATE_HZ} Hz, {fmt(best)} m), and torque total variation no worse than literal
BSMC's with the same position law at {PAPER_RATE_HZ} Hz. The outer loop dominates the error, so the ratio to the best
literal pair with the *same* position law is given too:

| pair at {FW_RATE_HZ} Hz | RMS after 20 s [m] | ratio to best literal (target ≤ {FIRMWARE_RMS_RATIO}) | ratio to best literal with the same position law | torque TV [N m/s] | literal BSMC's torque TV [N m/s] (target: not exceeded) |
|---|---|---|---|---|---|
""" + "\n".join(lines) + "\n"


def rate_section(sweep, q):
    def tracks_from(law):
        stable = [r for r in SWEEP_RATES_HZ if all(tracks(sweep[law, x]) for x in SWEEP_RATES_HZ if x >= r)]
        return min(stable) if stable else None
    bsmc_from = tracks_from("bb-bsmc")
    below = [r for r in SWEEP_RATES_HZ if bsmc_from and r < bsmc_from]
    edge = (max(below), bsmc_from) if below else None
    predicted = bool(edge) and edge[0] < q["rate_min_hz"] <= edge[1]
    if edge:
        edge_text = (f"The table shows bb-bsmc's edge between {edge[0]} Hz and {edge[1]} Hz, "
                     + ("as predicted." if predicted else f"**not** where predicted ({whole(q['rate_min_hz'])} Hz)."))
    else:
        edge_text = ("bb-bsmc tracks at every rate tried." if bsmc_from == SWEEP_RATES_HZ[0]
                     else "bb-bsmc does not track at any rate tried.")
    sat_from, fb_from = tracks_from("bb-sat"), tracks_from("bb-fbsmc")
    sat_text = ("so it is stable at every rate tried" if sat_from == SWEEP_RATES_HZ[0]
                else f"yet it tracks only from {sat_from} Hz" if sat_from else "yet it tracks at no rate tried")
    fb_text = ("tracks from the lowest rate tried" if fb_from == SWEEP_RATES_HZ[0]
               else f"tracks from {fb_from} Hz" if fb_from else "tracks at no rate tried")
    head = "| law (BB position loop) | " + " | ".join(f"{r} Hz" for r in SWEEP_RATES_HZ) + " | tracks from |"
    lines = [head, "|" + "---|" * (len(SWEEP_RATES_HZ) + 2)]
    for law in SWEEP_LAWS:
        cells = []
        for r in SWEEP_RATES_HZ:
            s = sweep[law, r]
            m = s["metrics"]
            cells.append((f"fault at {fmt(s['fault_t_s'])} s" if s["status"] == "fault" else
                          f"{fmt(m['rms_position_error_after_transient_m'])} / {fmt(m['torque_total_variation_Nmps'])}")
                         + ("" if tracks(s) else " ✗"))
        stable = [r for r in SWEEP_RATES_HZ if all(tracks(sweep[law, q]) for q in SWEEP_RATES_HZ if q >= r)]
        lines.append(f"| `{law}` | " + " | ".join(cells) + f" | {str(min(stable)) + ' Hz' if stable else 'never'} |")
    return f"""## Control-rate study

The undisturbed helix, {SWEEP_DURATION_S:g} s, for every attitude law behind bio-inspired backstepping. Each cell
gives the RMS position error after 20 s [m] / the torque total variation [N m/s]. ✗ marks a run that does
not track (RMS ≥ {SWEEP_STABLE_RMS_M} m or a fault). The last column gives the lowest rate from which every faster rate tracks.

{chr(10).join(lines)}

![rate study](figures/rate_study.png)

Why the literal laws need such rates (paper-notes C11). `S = ė_Ω + a1 e_Ω + a2∫e_Ω`
contains `ė_Ω`, and the torque applied over the last step appears in it directly:
`ė_Ω ≈ ẇ_c - I⁻¹ τ`. For BSMC, the shunting filter on S then closes an algebraic loop with small-signal
gain `E_S(k+1) ≈ E_S(k)(1 - h B_S / I)`. That is stable only for `h < 2 I_xx / B_S` = {fmt(q['h_max_s'])} s
({whole(q['rate_min_hz'])} Hz), and it rings once `h > I/B_S` (below {whole(q['ring_rate_hz'])} Hz). {edge_text}
SMC with sign chatters at every rate, with amplitude `k_s`. SAT with `k_s` = {fmt(q['ks_sat_over_I'])} I has loop
gain {fmt(q['ks_sat_over_I'])} in its linear zone, {sat_text}. `fbsmc` has no such loop and {fb_text}.
"""


def robustness_section(main, fw, robust, q, qd):
    def nominal(s, c):
        return main[s, c] if c in LITERAL else fw[s, c, FW_RATE_HZ]

    def rms(r):
        return r["metrics"]["rms_position_error_after_transient_m"]

    out = [f"""## Robustness beyond [P]

The literal pairs run at {PAPER_RATE_HZ} Hz, and the `fbsmc` pairs at {FW_RATE_HZ} Hz, all at the common limits. The scenario files are the built-ins with
one change each, written by `scripts/reproduce.py` into its work folder (`bioquad_sim --dump-scenario`,
then the change). Mismatch changes the plant only: the controller's model stays [P] Table 1.
Turbulence with drag, IMU errors and a state estimator, for every pair: `docs/wind.md` (`scripts/wind_study.sh`).
"""]
    for v, what in VARIANTS.items():
        for s in SCENARIOS:
            rows = [(c, robust[s, v, c]) for c in LITERAL + FIRMWARE]
            out.append(f"### {s}, {what}\n\n{metrics_table(rows)}\n")
    pairs = LITERAL + FIRMWARE
    complete = all(robust[s, v, c]["status"] == "complete" for s in SCENARIOS for v in VARIANTS for c in pairs)
    lines = []
    for v in VARIANTS:
        for s in SCENARIOS:
            lost = [c for c in pairs if rms(robust[s, v, c]) >= SWEEP_STABLE_RMS_M]
            spread = [rms(robust[s, v, c]) for c in pairs]
            lines.append(f"| {v} | {s} | {fmt(min(spread))}-{fmt(max(spread))} | "
                         + (", ".join(f"`{c}` ({fmt(rms(robust[s, v, c]))} m)" for c in lost) or "none") + " |")
    d_rms = {c: (rms(nominal("disturbed", c)), rms(robust["disturbed", "heavier", c]), rms(robust["disturbed", "lighter", c]))
             for c in ("cb-bsmc", "bb-bsmc")}
    lighter_correction = ((1 - MISMATCH["lighter"]) * qd["weight_N"] + qd["last_step_z_N"]) / qd["mass_kg"]
    out.append(f"""### What mismatch and noise change

Every run ends without a fault: {"yes" if complete else "**no**, see the status column"}. A run "loses
tracking" when its RMS error after 20 s is {SWEEP_STABLE_RMS_M} m or more:

| variant | scenario | RMS after 20 s, all pairs [m] | pairs that lose tracking |
|---|---|---|---|
""" + "\n".join(lines) + f"""

Mismatch mostly moves the steady offsets, since neither outer loop has integral action. A wrong mass is an
unmodelled vertical force, `(m_model/m_plant - 1)` times the weight. On the disturbed helix, CB+BSMC gives
{fmt(d_rms['cb-bsmc'][0])} m nominal, {fmt(d_rms['cb-bsmc'][1])} m heavier and {fmt(d_rms['cb-bsmc'][2])} m lighter.
BB+BSMC gives {fmt(d_rms['bb-bsmc'][0])}, {fmt(d_rms['bb-bsmc'][1])} and {fmt(d_rms['bb-bsmc'][2])} m. BB's commanded
acceleration is bounded by `k_V B_V` ({fmt(q['kV_BV_z'])} m/s² in z, [P] Eq. 12). On the lighter plant, the
controller's thrust is {fmt(100 * (1 / MISMATCH['lighter'] - 1))} % high. Add the staircase's last
{fmt(qd['last_step_z_N'])} N up, and the correction needed, `(1 - m_plant/m_model) g + F_z/m_model`, is
{fmt(lighter_correction)} m/s², {"beyond" if lighter_correction > q['kV_BV_z'] else "within"} that
bound{": BB cannot hold altitude there, unbounded CB can" if lighter_correction > q['kV_BV_z'] else ""}.
""")
    n = {c: robust["undisturbed", "noise", c]["metrics"] for c in pairs}
    vtv = {p: min(n[c]["velocity_command_total_variation_mps2"] for c in pairs if c.startswith(p)) for p in ("cb", "bb")}
    vtv_max = {p: max(n[c]["velocity_command_total_variation_mps2"] for c in pairs if c.startswith(p)) for p in ("cb", "bb")}
    ttv = {c: n[c]["torque_total_variation_Nmps"] for c in pairs}
    low_pass = vtv_max["bb"] < vtv["cb"] / NOISE_LOW_PASS
    rate_filtered = ttv["bb-bsmc"] < ttv["bb-smc"] / NOISE_LOW_PASS  # clearly smoother than the sign law
    out.append(f"""### Does the shunting filter give low-pass robustness to noise? {verdict(low_pass and rate_filtered, low_pass)}

Rule: holds when both parts below hold, partly holds when the outer-loop part does.

[P] (Sec. 3.1, 3.2) credits the shunting model with the properties of a low-pass filter. Undisturbed, with noise:
- **Outer loop.** The velocity command's total variation is {fmt(vtv['bb'])}-{fmt(vtv_max['bb'])} m/s² for the BB
  pairs, against {fmt(vtv['cb'])}-{fmt(vtv_max['cb'])} m/s² for CB. CB passes `k_P` times the position noise
  straight to `v_c`. BB's `E_P` is a first-order lag with time constant `1/A_P` = {fmt(q['tau_P_s'])} s in
  small signal. The filter {"does" if low_pass else "does **not**"} smooth the command (rule: BB's largest below
  CB's smallest over {NOISE_LOW_PASS}): this part of the claim {"holds" if low_pass else "does not hold"}.
- **Rate loop.** The torque's total variation under noise is {fmt(ttv['bb-smc'])} N m/s for BB+SMC,
  {fmt(ttv['bb-sat'])} for BB+SAT, {fmt(ttv['bb-bsmc'])} for BB+BSMC and {fmt(ttv['bb-fbsmc'])} for BB+FBSMC.
  The literal surface differences the noisy rate at {whole(q['control_rate_hz'])} Hz, so `ė_Ω` carries the gyro
  noise multiplied by 1/h = {whole(q['control_rate_hz'])} 1/s. BSMC's filter sees that input through the fast
  loop of C11, whose bandwidth is about `B_S/I` = {whole(q['BS_over_I'])} rad/s. BSMC's torque is
  {"smoother" if rate_filtered else "not smoother"} than SMC's under noise (rule: below SMC's over
  {NOISE_LOW_PASS}). That part of the claim
  {"holds" if rate_filtered else "does not hold"}. The firmware-rate variant's surface holds no
  derivative, and its torque is the smoothest here.
- **Tracking.** The RMS error after 20 s is {fmt(rms(robust['undisturbed', 'noise', 'cb-bsmc']))} m for
  CB+BSMC and {fmt(rms(robust['undisturbed', 'noise', 'bb-bsmc']))} m for BB+BSMC, against
  {fmt(rms(main['undisturbed', 'cb-bsmc']))} m and {fmt(rms(main['undisturbed', 'bb-bsmc']))} m without noise.
""")
    return "\n".join(out)


# ---------------------------------------------------------------------------------------------------
# Every controller (issue 12, docs/controllers.md): the pairs of `bioquad_sim --list` on both scenarios.
# ---------------------------------------------------------------------------------------------------
LITERAL_RATE_LAWS = ("smc", "sat", "bsmc")  # [P]'s rate laws: they need the paper preset's 10 kHz (C11)
CONTROLLER_RATE_HZ = FW_RATE_HZ  # every other pair runs at the firmware preset's rate
HOLD_M = 0.1  # "holds the helix": the metrics' own tracking radius
BBI_TARGET_M = 0.05  # issue 12 item 3: bbi's disturbed RMS error after 20 s, with every attitude law
OUTER_SPREAD = 1.1  # "the outer loop sets the error": within each position law, max/min over attitude laws below this
SAME_REL = 0.01  # two speeds "equal" (a jump and the speed it is explained by) within this relative difference


def controller_names(sim):
    """The pairs in bioquad::controller_kinds order, from `bioquad_sim --list`."""
    text = subprocess.run([str(sim), "--list"], capture_output=True, text=True, check=True).stdout
    return text.split("controllers:\n", 1)[1].split()


def controller_rate_hz(name):
    return PAPER_RATE_HZ if name.rsplit("-", 1)[-1] in LITERAL_RATE_LAWS and "-" in name else CONTROLLER_RATE_HZ


TRANSIENT_S = 20.0  # the metrics' "after the transient" (docs/simulator.md)
LIMIT_TIMES = [  # (summary key, column title, what binds)
    ("time_at_tilt_limit_s", "tilt limit [s]", "the tilt limit"),
    ("time_at_position_integral_limit_s", "outer integral at bound [s]", "the outer loop's integral bound"),
    ("time_at_rate_integral_limit_s", "rate integral at bound [s]", "the rate integral's bound"),
    ("time_at_rotor_limits_s", "rotors at limits [s]", "the rotor limits"),
]


def step_bounds(disturbed):
    """The segments' starts: the transient's end and every disturbance step after it (the staircase)."""
    steps = sorted(x["t_s"] for x in disturbed["disturbance"]["force_W"]["steps"])
    return [TRANSIENT_S] + [t for t in steps if TRANSIENT_S < t < disturbed["duration_s"]]


def ways(names, dumped):
    """(controller, way, --set settings): every pair at its own limits ("own"), and the pairs whose own
    limits differ from the common set also at the common limits ("common")."""
    d = dumped["disturbed"]
    out = [(c, "own", ()) for c in names]
    out += [(c, "common", tuple(limits.common_sets(d, c))) for c in limits.differing(d, names)]
    return out


def controllers_jobs(names, dumped):
    """The runs the comparison needs beyond [P]'s own (which reuse the main and firmware runs): every other
    pair on both scenarios, the pairs whose limits differ at the common limits too, and each pair's disturbed
    flight cut at every step of the staircase (cumulative metrics, differenced into each step's share)."""
    jobs = {("ctl", s, c, "own"): (s, c, controller_rate_hz(c), None, True) for s in SCENARIOS for c in names
            if c not in LITERAL and c not in FIRMWARE}
    for c, way, sets in ways(names, dumped):
        if way != "own":
            jobs.update({("ctl", s, c, way): (s, c, controller_rate_hz(c), None, True, None, sets, way)
                         for s in SCENARIOS})
        jobs.update({("cut", c, way, b): ("disturbed", c, controller_rate_hz(c), b, False, None, sets, way)
                     for b in step_bounds(dumped["disturbed"])})
    return jobs


# PX4's own loop rates and command limits (docs/controllers.md, "Limits"): the pairs with PX4's position law,
# logged at every control sample (the CSV holds the velocity and rate commands after PX4's clamps).
AT_BOUND_REL = 1e-9  # a command within this relative distance of its bound is at it
PX4_BLOCK = ("<!-- px4-command-limits:begin -->", "<!-- px4-command-limits:end -->")  # in docs/controllers.md


def px4_law_pairs(names):
    return [c for c in names if limits.position_law(c) == "px4"]


def px4_ways(names, dumped):
    """(controller, way, rate [Hz], --set settings) of the every-sample flights: each pair with PX4's position
    law at its own and at the common limits, every loop at its control rate, and the pairs whose every loop is
    PX4's at PX4's own loop rates (scripts/limits.py)."""
    d = dumped["disturbed"]
    out = []
    for c in px4_law_pairs(names):
        out += [(c, "own", controller_rate_hz(c), ()), (c, "common", controller_rate_hz(c), tuple(limits.common_sets(d, c)))]
        rates = limits.own_loop_rates(c)
        if rates:
            outer = tuple(f"controller.{k}={rates[k]}" for k in ("attitude_rate_hz", "position_rate_hz"))
            out.append((c, "rates", rates["control_rate_hz"], outer))
            out.append((c, "rates_lag", rates["control_rate_hz"], outer + (f"motor.time_constant_s={campaign_motor_lag_s()!r}",)))
            out.append((c, "outer", controller_rate_hz(c), outer))  # PX4's outer loop rates, the rate loop as compared
    return out


def campaign_motor_lag_s():
    """The robustness campaign's base motor lag (examples/campaigns/gusty_helix.toml): [P]'s scenarios have none."""
    return tomllib.loads((ROOT / "examples" / "campaigns" / "gusty_helix.toml").read_text())["motor"]["time_constant_s"]


def px4_jobs(names, dumped):
    return {("every", s, c, way): (s, c, r, None, True, r, sets, f"{way}_every")
            for c, way, r, sets in px4_ways(names, dumped) for s in SCENARIOS}


def command_limit_times(path, scenario, controller):
    """(time with PX4's velocity command at one of its bounds, time with its rate command at one) [s] over a
    CSV logged at every control sample; the rate's is None when the pair's attitude law is not PX4's."""
    pos = scenario["controller"]["px4_position"]
    w_max = scenario["controller"]["px4_attitude"]["max_rate_radps"] if controller.split("-")[-1] == "px4" else None
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].strip().split(",")
    i = {n: head.index(n) for n in ("t", "vx_c", "vy_c", "vz_c", "p_c", "q_c", "r_c")}
    at = lambda x, bound: abs(x) >= bound * (1 - AT_BOUND_REL)
    n_v = n_w = 0
    ts = []
    for line in lines[1:]:
        v = [float(x) for x in line.split(",")[:max(i.values()) + 1]]
        ts.append(v[i["t"]])
        xy = (v[i["vx_c"]] ** 2 + v[i["vy_c"]] ** 2) ** 0.5
        vz = v[i["vz_c"]]
        n_v += at(xy, pos["max_speed_xy_mps"]) or (vz > 0 and at(vz, pos["max_climb_mps"])) or \
            (vz < 0 and at(vz, pos["max_descent_mps"]))
        if w_max:
            n_w += any(at(v[i[k]], b) for k, b in zip(("p_c", "q_c", "r_c"), w_max))
    dt = ts[1] - ts[0]
    return n_v * dt, (n_w * dt if w_max else None)


def px4_section(names, every, dumped):
    """docs/results.md's subsection and docs/controllers.md's sentence: the pairs with PX4's position law at
    PX4's own loop rates beside the comparison's, and how long PX4's velocity and rate command limits bind."""
    d0 = dumped["disturbed"]
    pos, att = d0["controller"]["px4_position"], d0["controller"]["px4_attitude"]
    ways = px4_ways(names, dumped)
    times = {(s, c, w): command_limit_times(every[s, c, w]["csv"], d0, c) for c, w, _, _ in ways for s in SCENARIOS}

    def label(c, w, r):
        lim = limits.common_limits(d0) if w == "common" else limits.limits_of(d0, c)
        own_rates = limits.own_loop_rates(c)
        loops = {"rates": f"PX4's loop rates: {limits.describe_rates(own_rates)}" if own_rates else "",
                 "rates_lag": f"PX4's loop rates, motor lag {fmt(campaign_motor_lag_s() * 1000)} ms" if own_rates else "",
                 "outer": f"PX4's outer loop rates (attitude {whole(own_rates['attitude_rate_hz'])} Hz, position "
                          f"{whole(own_rates['position_rate_hz'])} Hz), rate loop at {whole(r)} Hz" if own_rates else ""
                 }.get(w, f"every loop at {whole(r)} Hz")
        return ("common: " if w == "common" else "own: ") + limits.describe(lim) + "; " + loops
    def late(f, key):  # an after-the-transient metric: "—" for a flight that faulted before it
        return "—" if f["status"] == "fault" and f["fault_t_s"] < TRANSIENT_S else cell(f, key)
    head = ("| pair | scenario | limits and loop rates | RMS err after 20 s [m] | max err after 20 s [m] | tilt limit [s] | "
            "rotors at limits [s] | velocity command at a bound [s] | rate command at a bound [s] | status |")
    lines = [head, "|" + "---|" * 10]
    for c, w, r, _ in ways:
        for s in SCENARIOS:
            f = every[s, c, w]
            tv, tw = times[s, c, w]
            lines.append(f"| `{c}` | {s} | {label(c, w, r)} | {late(f, 'rms_position_error_after_transient_m')} | "
                         f"{late(f, 'max_position_error_after_transient_m')} | {fmt(f['metrics']['time_at_tilt_limit_s'])} | "
                         f"{fmt(f['metrics']['time_at_rotor_limits_s'])} | {fmt(tv)} | "
                         f"{'-' if tw is None else fmt(tw)} | {status(f)} |")
    compared = {k: t for k, t in times.items() if k[2] in ("own", "common")}  # the flights the tables fly
    v_max = max(t[0] for t in compared.values())
    w_times = [t[1] for t in compared.values() if t[1] is not None]
    w_max = max(w_times) if w_times else None
    others = {k: t for k, t in times.items() if k not in compared and (t[0] > 0 or (t[1] or 0) > 0)}
    bounds_v = (f"`max_speed_xy_mps` {fmt(pos['max_speed_xy_mps'])} m/s, `max_climb_mps` {fmt(pos['max_climb_mps'])} m/s, "
                f"`max_descent_mps` {fmt(pos['max_descent_mps'])} m/s")
    bounds_w = "`max_rate_radps` (" + ", ".join(f"{fmt(x * 180 / 3.141592653589793)}" for x in att["max_rate_radps"]) + ") deg/s"
    flights = (f"{len(compared)} flights of the pairs with PX4's position law on [P]'s two scenarios at their own and "
               f"at the common limits, every loop at its control rate (logged at every control sample: `docs/results.md`, "
               f"\"PX4's own loop rates and command limits\")")

    def binds(t, what, bounds):
        if t == 0:
            return (f"PX4's {what} limits ({bounds}) do not bind in any of them: no control sample has a command "
                    f"at a bound, so with the limits removed these flights would be the same")
        return f"PX4's {what} limits ({bounds}) bind for up to {fmt(t)} s of a flight"
    if v_max == 0 and w_max == 0:
        sentence = (f"In the {flights}, neither PX4's velocity command limits ({bounds_v}) nor its rate command limits "
                    f"({bounds_w}) bind: no control sample has a command at a bound, so with them removed these flights "
                    f"would be the same.")
    else:
        sentence = f"In the {flights}, " + binds(v_max, "velocity command", bounds_v) + "; " + (
            binds(w_max, "rate command", bounds_w) if w_max is not None else "no pair flies PX4's rate command limits") + "."
    if others:
        sentence += " At other loop rates: " + "; ".join(
            f"`{c}` {s} with { {'rates': 'PX4', 'rates_lag': 'PX4 (motor lag)'}.get(w, 'PX4 outer')} loop rates, velocity command at a bound "
            f"{fmt(t[0])} s" + ("" if t[1] is None else f", rate command {fmt(t[1])} s") +
            (f" of a flight that faults at t = {fmt(every[s, c, w]['fault_t_s'])} s" if every[s, c, w]["status"] == "fault" else "")
            for (s, c, w), t in others.items()) + "."
    text_rates = []
    for c, w, r, _ in ways:
        if w != "rates":
            continue
        rate_hz = limits.own_loop_rates(c)["control_rate_hz"]
        bw = (d0["controller"]["px4_rate"]["k_p"][0] * d0["controller"]["px4_rate"]["torque_scale_Nm"][0] /
              d0["controller"]["model"]["inertia_kgm2"][0])

        def result(f):
            if f["status"] == "fault":
                m = f["metrics"]
                return (f"faults at t = {fmt(f['fault_t_s'])} s ({f['fault_cause']}; rotors at their limits for "
                        f"{fmt(m['time_at_rotor_limits_s'])} s, commanded tilt at its limit for {fmt(m['time_at_tilt_limit_s'])} s)")
            return (f"reaches {late(f, 'rms_position_error_after_transient_m')} m RMS after 20 s (max "
                    f"{late(f, 'max_position_error_after_transient_m')} m)")
        for s in SCENARIOS:
            text_rates.append(
                f"{s.capitalize()}: at PX4's own loop rates `{c}` {result(every[s, c, 'rates'])}; with its outer loops at "
                f"PX4's rates and the rate loop at {whole(controller_rate_hz(c))} Hz it {result(every[s, c, 'outer'])}; with "
                f"every loop at {whole(controller_rate_hz(c))} Hz, as in the tables above, it {result(every[s, c, 'own'])}; at "
                f"PX4's loop rates with the robustness campaign's motor lag of {fmt(campaign_motor_lag_s() * 1000)} ms "
                f"([P]'s scenarios have none: the rotors follow their commands at once) it {result(every[s, c, 'rates_lag'])}.")
        text_rates.append(
            f"For scale: PX4's rate P (`MC_ROLLRATE_P` {fmt(d0['controller']['px4_rate']['k_p'][0])}) acts on [P]'s vehicle through the "
            f"torque scale (docs/controllers.md, \"PX4-style\"): a rate-loop bandwidth of {fmt(bw)} rad/s about x, "
            f"so bandwidth times sample period is {fmt(bw / rate_hz)} at {whole(rate_hz)} Hz against {fmt(bw / controller_rate_hz(c))} "
            f"at {whole(controller_rate_hz(c))} Hz. So the tables compare `{c}` with its rate loop at "
            f"{whole(controller_rate_hz(c))} Hz, the rate every pair but [P]'s literal rate laws flies at.")
    md = f"""### PX4's own loop rates and command limits

Every pair with PX4's position law, logged at every control sample (the CSV's velocity and rate commands
are PX4's after its clamps): at its own and at the common thrust-vector limits with every loop at its
control rate, as in the tables above, and `px4`, whose every loop is PX4's, also at PX4's own loop rates
(docs/controllers.md, "Limits"), with [P]'s instant rotors and with the robustness campaign's motor lag. A command is at a bound when it is within a relative {AT_BOUND_REL:g} of it;
the rate command's bound applies only where the attitude law is PX4's ("-" otherwise).

{chr(10).join(lines)}

{' '.join(text_rates)}

{sentence}
"""
    return md, sentence


def logged_error(path):
    """(t, |P_d - P|) of every row of a trajectory CSV."""
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].strip().split(",")
    i = {n: head.index(n) for n in ("t", "x", "y", "z", "x_d", "y_d", "z_d")}
    out = []
    for line in lines[1:]:
        v = line.split(",")
        e = sum((float(v[i[a + "_d"]]) - float(v[i[a]])) ** 2 for a in "xyz") ** 0.5
        out.append((float(v[i["t"]]), e))
    return out


def loss(full, cuts, bounds):
    """Where a disturbed flight leaves the radius after the transient, and what binds while it does: per
    step of the staircase, the first logged sample outside, the peak of the log, and the time at each limit
    (the difference of the cumulative metrics of the flight cut at the step's ends). None if it never leaves."""
    err = logged_error(full["csv"])
    ends = bounds[1:] + [None]
    segs = []
    for k, (a, b) in enumerate(zip(bounds, ends)):
        inside = [(t, e) for t, e in err if t >= a and (b is None or t < b)]
        if not inside:
            continue
        peak_t, peak = max(inside, key=lambda x: x[1])
        out = [t for t, e in inside if e > HOLD_M]
        after = full["metrics"] if b is None else cuts[b]["metrics"]
        before = cuts[a]["metrics"]
        segs.append({"from": a, "to": b if b is not None else full["t_end_s"], "peak": peak, "peak_t": peak_t,
                     "first_out": out[0] if out else None, "outside_s": len(out) / CSV_LOG_RATE_HZ,
                     "times": {key: after[key] - before[key] for key, _, _ in LIMIT_TIMES}})
    left = [g for g in segs if g["first_out"] is not None]
    if not left:
        return None
    worst = max(segs, key=lambda g: g["peak"])
    key, _, what = max(LIMIT_TIMES, key=lambda x: worst["times"][x[0]])
    binds = (f"{what}, {fmt(worst['times'][key])} s of {fmt(worst['to'] - worst['from'])} s"
             if worst["times"][key] > 0 else "none")
    return {"segments": segs, "left": left, "worst": worst, "binds": binds}


def loss_table(rows):
    """rows: (pair, limits text, loss()). One row per flight that leaves the radius."""
    head = ("| pair | limits | outside 0.1 m after 20 s [s] | steps it leaves the radius in (from t [s]) | "
            "worst step (from t [s]) | first outside in it [s] | peak err [m] | at t [s] | " +
            " | ".join(title for _, title, _ in LIMIT_TIMES) + " | longest at a limit in the worst step |")
    lines = [head, "|" + "---|" * (9 + len(LIMIT_TIMES))]
    for pair, lim, l in rows:
        w = l["worst"]
        lines.append(f"| `{pair}` | {lim} | {fmt(sum(g['outside_s'] for g in l['segments']))} | "
                     f"{', '.join(fmt(g['from']) for g in l['left'])} | {fmt(w['from'])} | {fmt(w['first_out'])} | "
                     f"{fmt(w['peak'])} | {fmt(w['peak_t'])} | " +
                     " | ".join(fmt(w["times"][k]) for k, _, _ in LIMIT_TIMES) + f" | {l['binds']} |")
    return "\n".join(lines)


def controllers_section(names, main, fw, ctl, cut, q, dumped):
    def run(s, c, way="own"):
        if way == "own" and c in LITERAL:
            return main[s, c]
        if way == "own" and c in FIRMWARE:
            return fw[s, c, CONTROLLER_RATE_HZ]
        return ctl[s, c, way]

    d0 = dumped["disturbed"]
    bounds = step_bounds(d0)
    common = limits.describe(limits.common_limits(d0))
    differ = limits.differing(d0, names)

    def lim_text(c, way):
        if way == "common" or c not in differ:
            return "common"
        return f"own: {limits.describe(limits.limits_of(d0, c))}"

    lost = {}
    for c, way, _ in ways(names, dumped):
        l = loss(run("disturbed", c, way), {b: cut[c, way, b] for b in bounds}, bounds)
        if l:
            lost[c, way] = l
    losses = [(c, lim_text(c, way), l) for (c, way), l in lost.items()]
    by_scenario = {s: [(c, lim_text(c, way), run(s, c, way)) for c in differ for way in ("own", "common")]
                   for s in SCENARIOS}
    px4_text = []
    for c in differ:
        own_l = lost.get((c, "own"))
        r_own, r_com = run("disturbed", c, "own"), run("disturbed", c, "common")
        m_own, m_com = r_own["metrics"], r_com["metrics"]
        text = f"At its own limits ({limits.describe(limits.limits_of(d0, c))}), `{c}`"
        if own_l:
            w = own_l["worst"]
            others = [g for g in own_l["segments"] if g is not w]
            if others:
                text += (f" holds the other steps of the staircase to at most {fmt(max(g['peak'] for g in others))} m"
                         f" (100 Hz log); the step from t = {fmt(w['from'])} s")
            else:
                text += f" leaves the radius in the step from t = {fmt(w['from'])} s, which"
            text += (f" takes it to {fmt(w['peak'])} m at t = {fmt(w['peak_t'])} s, while its commanded tilt is at the"
                     f" limit for {fmt(w['times']['time_at_tilt_limit_s'])} s of that step's {fmt(w['to'] - w['from'])} s"
                     f" (outer integral at its bound {fmt(w['times']['time_at_position_integral_limit_s'])} s, rate"
                     f" integral {fmt(w['times']['time_at_rate_integral_limit_s'])} s, rotors at their limits"
                     f" {fmt(w['times']['time_at_rotor_limits_s'])} s).")
        else:
            text += " stays within the radius after 20 s."
        text += (f" At the common limits it reaches {fmt(m_com['rms_position_error_after_transient_m'])} m RMS after 20 s"
                 f" (max {fmt(m_com['max_position_error_after_transient_m'])} m, tilt limit"
                 f" {fmt(m_com['time_at_tilt_limit_s'])} s), against {fmt(m_own['rms_position_error_after_transient_m'])} m"
                 f" (max {fmt(m_own['max_position_error_after_transient_m'])} m, tilt limit"
                 f" {fmt(m_own['time_at_tilt_limit_s'])} s) at its own.")
        px4_text.append(text)

    def rms(s, c):
        return run(s, c)["metrics"]["rms_position_error_after_transient_m"]

    bbi = [c for c in names if c.startswith("bbi-")]
    ref = "bb-bsmc"
    rows = []
    for c in bbi:
        d, u = rms("disturbed", c), rms("undisturbed", c)
        rows.append(f"| `{c}` | {run('disturbed', c)['control_rate_hz']:g} | {fmt(d)} "
                    f"({'met' if d <= BBI_TARGET_M else 'not met'}) | {fmt(u)} "
                    f"({fmt(u / rms('undisturbed', ref), 6)} times: {'met' if u <= rms('undisturbed', ref) else 'not met'}) | "
                    f"{fmt(run('disturbed', c)['metrics']['max_velocity_command_jump_mps'])} | "
                    f"{fmt(run('disturbed', c)['metrics']['peak_velocity_command_error_mps'])} |")
    met = all(rms("disturbed", c) <= BBI_TARGET_M for c in bbi)
    worst_bbi = max(bbi, key=lambda c: rms("disturbed", c))
    best = min(names, key=lambda c: rms("disturbed", c))
    best_other = min((c for c in names if not c.startswith("bbi-")), key=lambda c: rms("disturbed", c))
    bb_best = min((c for c in names if c.startswith("bb-")), key=lambda c: rms("disturbed", c))
    integral = [c for c in names if limits.position_law(c) in ("px4", "bbi")]  # PX4's velocity integral, bbi's
    no_integral = [c for c in names if c not in integral]
    floor = min(rms("disturbed", c) for c in no_integral)
    holders = [c for c in names if rms("disturbed", c) <= HOLD_M]
    holders_common = [c for c in names
                      if run("disturbed", c, "common" if c in differ else "own")["metrics"]
                      ["rms_position_error_after_transient_m"] <= HOLD_M]
    # Position-law families: the pairs "POS-ATT" sharing POS, with at least two attitude laws.
    families = {}
    for c in names:
        if "-" in c:
            families.setdefault(c.split("-", 1)[0], []).append(c)
    families = {f: cs for f, cs in families.items() if len(cs) > 1}
    spread = {f: max(rms("disturbed", c) for c in cs) / min(rms("disturbed", c) for c in cs)
              for f, cs in families.items()}
    fam_min = {f: min(rms("disturbed", c) for c in cs) for f, cs in families.items()}
    between = max(fam_min.values()) / min(fam_min.values())
    outer_sets = max(spread.values()) < OUTER_SPREAD < between
    spread_text = ", ".join(f"{f}-* {fmt(spread[f], 4)}" for f in families)
    cb_pairs = [c for c in names if c.startswith("cb-")]
    jump_cb = min(run("undisturbed", c)["metrics"]["max_velocity_command_jump_mps"] for c in cb_pairs)
    cb_is_gain = all(abs(run("undisturbed", c)["metrics"]["max_velocity_command_jump_mps"] - q["kP_eP0"])
                     <= SAME_REL * q["kP_eP0"] for c in cb_pairs)
    jump_px4 = run("undisturbed", "px4")["metrics"]["max_velocity_command_jump_mps"]
    jump_bbi = max(run("undisturbed", c)["metrics"]["max_velocity_command_jump_mps"] for c in bbi)
    bbi_feedforward = jump_bbi <= (1 + SAME_REL) * q["v_d0"]
    bound = max(run("disturbed", c)["metrics"]["peak_velocity_command_error_mps"] for c in bbi)
    px4_d = rms("disturbed", "px4")
    return f"""## Every controller on [P]'s scenarios

Every pair of `bioquad_sim --list` (docs/controllers.md), {fmt(main['undisturbed', LITERAL[0]]['duration_s'])} s of each scenario. Pairs with one of [P]'s
literal rate laws ({", ".join(LITERAL_RATE_LAWS)}) run at the paper preset's {PAPER_RATE_HZ} Hz, which they need (paper-notes
C11); every other pair runs at {CONTROLLER_RATE_HZ} Hz, the firmware preset's rate, every loop of every pair at its
control rate. Gains: [P] Table 2 for [P]'s laws, docs/controllers.md for the others.

Limits (docs/controllers.md, "Limits"): in the two tables below every pair flies at its own defaults. For
every pair but {", ".join(f"`{c}`" for c in differ) or "none"} those are the common set, [P]'s thrust-vector
limits ({common}, paper-notes C4, C5). {", ".join(f"`{c}`" for c in differ)} {"keeps its source's" if len(differ) == 1 else "keep their sources'"}
({"; ".join(f"`{c}`: {limits.describe(limits.limits_of(d0, c))}" for c in differ)}), and {"flies" if len(differ) == 1 else "fly"} at the common
limits too in "The baselines at both sets of limits" below. Limits that only a baseline's own structure has
(PX4's velocity-command, rate-command and integrator bounds, bbi's estimate bound) are the same in both runs;
how long PX4's command limits bind, and `px4` at PX4's own loop rates, are in "PX4's own loop rates and
command limits" below.

### Undisturbed ([P] Sec. 4.1)

{metrics_table([(c, run('undisturbed', c)) for c in names])}

### Disturbed ([P] Sec. 4.2)

{metrics_table([(c, run('disturbed', c)) for c in names])}

### The baselines at both sets of limits

Each pair whose own limits differ from the common set, at its own limits and at the common limits ({common}):

{metrics_table(by_scenario["undisturbed"], True)}

Disturbed:

{metrics_table(by_scenario["disturbed"], True)}

### Where each disturbed flight leaves the radius, and what binds

Every disturbed flight above that is farther than {HOLD_M} m from the reference at some logged sample after
{fmt(TRANSIENT_S)} s, at its own limits and (the pairs of the table above) at the common limits. The flight
is split at the steps of [P]'s staircase (t = {", ".join(fmt(b) for b in bounds[1:])} s). Times outside the
radius, first exits and peaks are read from the {CSV_LOG_RATE_HZ} Hz log; the times at each limit are exact (the
metrics of `docs/simulator.md`, differenced between the flight cut at the step's start and at its end).
The worst step is the one with the largest logged error; the last column names the limit held longest in it,
"none" when no limit binds there: the error is then the law's own response to the step (a steady offset
without integral action, a transient while an integral catches up).

{loss_table(losses)}

{chr(10).join(chr(10) + t for t in px4_text).strip()}

### What the comparison shows

Under [P]'s staircase, with every pair at its own limits, the pairs within {HOLD_M} m RMS after 20 s are
{', '.join(f'`{c}`' for c in holders) or 'none'}; with every pair at the common limits, {', '.join(f'`{c}`' for c in holders_common) or 'none'}.
At their own limits, the best pair is `{best}` ({fmt(rms('disturbed', best))} m); the best of the others is `{best_other}`
({fmt(rms('disturbed', best_other))} m), against {fmt(rms('disturbed', bb_best))} m for [P]'s best
bio-inspired pair `{bb_best}`. Every pair without an integral term (all but {", ".join(f"`{c}`" for c in integral if not c.startswith("bbi-"))} and bbi){", each at the common limits," if not set(no_integral) & set(differ) else ""} ends at least {fmt(floor)} m off.

Does the outer loop set the disturbed error? {verdict(outer_sets)} (rule: within every position law the
largest disturbed RMS error over its attitude laws is below {OUTER_SPREAD} times the smallest, while the best
results of two position laws differ by more than that). Largest over smallest, per position law: {spread_text};
between position laws: {fmt(between)}.

The geometric controller `lee` tracks the undisturbed helix to {fmt(rms('undisturbed', 'lee'))} m ({"at its own limits" if "lee" in differ else "at the common limits"}). `px4`, which has a velocity integral, reaches {fmt(px4_d)} m disturbed at PX4's limits: {"within" if px4_d <= HOLD_M else "outside"} the
{HOLD_M} m radius, and {"below" if px4_d < floor else "not below"} the best pair without integral action
({fmt(floor)} m{", at the common limits" if not set(no_integral) & set(differ) else ""}); at the common limits it reaches
{fmt(run('disturbed', 'px4', 'common' if 'px4' in differ else 'own')['metrics']['rms_position_error_after_transient_m'])} m
(the section above says where and why; at PX4's own loop rates: "PX4's own loop rates and command limits"
below). The largest step-to-step change of the velocity command is at least {fmt(jump_cb)} m/s for every
CB pair (`|k_P e_P(0)|` = {fmt(q['kP_eP0'])} m/s: {"the same within " + fmt(100 * SAME_REL) + " % for every CB pair" if cb_is_gain else "**not** the same"}),
{fmt(jump_px4)} m/s for `px4` (at its own limits), and at most {fmt(jump_bbi)} m/s for bbi (the helix's own initial speed
`|dP_d/dt(0)|` = {fmt(q['v_d0'])} m/s: {"not exceeded by more than " + fmt(100 * SAME_REL) + " %" if bbi_feedforward else "**exceeded**"}).

### Bio-inspired backstepping with bounded integral action (paper-notes C15)

Target (issue 12 item 3): RMS position error after 20 s on the disturbed scenario ≤ {BBI_TARGET_M} m with
every attitude law bbi pairs with, and undisturbed no worse than `{ref}` ({fmt(rms('undisturbed', ref))} m).
The velocity command keeps BB's properties: no jump beyond the reference's speed at t = 0
({"kept" if bbi_feedforward else "**not kept**"}, above), and `abs(v_c - v_ref)` bounded by `|k_P B_P|` =
{fmt(q['kP_BP'])} m/s ([P] Eq. (12); the peak below is at most {fmt(bound)} m/s: {"inside" if bound <= q['kP_BP'] else "**outside**"}).

| pair | rate [Hz] | disturbed RMS after 20 s [m] (target ≤ {BBI_TARGET_M}) | undisturbed RMS after 20 s [m] (target ≤ `{ref}`'s) | max v_c jump [m/s] | peak abs(v_c - v_ref) [m/s] |
|---|---|---|---|---|---|
""" + "\n".join(rows) + f"""

The disturbed target is {'met by every bbi pair' if met else 'not met'}: the largest is `{worst_bbi}`
({fmt(rms('disturbed', worst_bbi))} m), against {fmt(rms('disturbed', 'bb-bsmc'))} m for `bb-bsmc`{", both at the common limits" if worst_bbi not in differ and "bb-bsmc" not in differ else ""}.
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim", type=Path, default=ROOT / "build" / "release" / "apps" / "bioquad_sim")
    parser.add_argument("--work", type=Path, default=ROOT / "build" / "reproduce")
    parser.add_argument("--docs", type=Path, default=ROOT / "docs")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--reuse", action="store_true",
                        help="reuse runs in --work written after the simulator was built (same binary, same results)")
    args = parser.parse_args()
    if not args.sim.exists():
        parser.exit(2, f"{parser.prog}: error: {args.sim}: no simulator (build it: scripts/reproduce.sh)\n")
    args.work.mkdir(parents=True, exist_ok=True)
    (args.docs / "figures").mkdir(parents=True, exist_ok=True)
    run = Runner(args.sim, args.work, args.reuse)
    dumped = {s: tomllib.loads(subprocess.run([str(args.sim), "--dump-scenario", s], capture_output=True, text=True,
                                              check=True).stdout) for s in SCENARIOS}
    q = derived(dumped["undisturbed"])
    qd = {"last_step_z_N": dumped["disturbed"]["disturbance"]["force_W"]["steps"][-1]["value"][2],
          "mass_kg": dumped["disturbed"]["vehicle"]["mass_kg"],
          "weight_N": dumped["disturbed"]["vehicle"]["mass_kg"] * dumped["disturbed"]["vehicle"]["gravity_mps2"]}

    jobs = {("main", s, c): (s, c, PAPER_RATE_HZ, None, True) for s in SCENARIOS for c in LITERAL}
    jobs.update({("fw", s, c, r): (s, c, r, None, True) for s in SCENARIOS for c in FIRMWARE for r in FIRMWARE_RATES_HZ})
    jobs.update({("sweep", law, r): ("undisturbed", law, r, SWEEP_DURATION_S, False)
                 for law in SWEEP_LAWS for r in SWEEP_RATES_HZ})
    jobs.update({("zoom", c): ("undisturbed", c, PAPER_RATE_HZ, ZOOM_DURATION_S, True, PAPER_RATE_HZ)
                 for c in ZOOM_PAIRS})
    files = {(s, v): variant_scenario(args.sim, args.work, s, v) for s in SCENARIOS for v in VARIANTS}
    jobs.update({("robust", s, v, c): (files[s, v], c, PAPER_RATE_HZ if c in LITERAL else FW_RATE_HZ)
                 for s in SCENARIOS for v in VARIANTS for c in LITERAL + FIRMWARE})
    names = controller_names(args.sim)
    jobs.update(controllers_jobs(names, dumped))
    jobs.update(px4_jobs(names, dumped))
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {key: pool.submit(run, *spec) for key, spec in jobs.items()}
        results = {key: f.result() for key, f in futures.items()}
    main_runs = {k[1:]: v for k, v in results.items() if k[0] == "main"}
    fw = {k[1:]: v for k, v in results.items() if k[0] == "fw"}
    sweep = {k[1:]: v for k, v in results.items() if k[0] == "sweep"}
    zoom = {k[1]: v["csv"] for k, v in results.items() if k[0] == "zoom"}
    robust = {k[1:]: v for k, v in results.items() if k[0] == "robust"}
    ctl = {k[1:]: v for k, v in results.items() if k[0] == "ctl"}
    cut = {k[1:]: v for k, v in results.items() if k[0] == "cut"}
    every = {k[1:]: v for k, v in results.items() if k[0] == "every"}
    px4_md, px4_sentence = px4_section(names, every, dumped)

    figs = args.docs / "figures"
    csv = {key: main_runs[key]["csv"] for key in main_runs}
    figure_md = []
    for s, tag in (("undisturbed", ("4", "5", "6")), ("disturbed", ("8", "9", "10"))):
        t = plot([csv[s, c] for c in LITERAL], figs, f"{s}_all_", "trajectory")
        c5 = plot([csv[s, c] for c in ("cb-sat", "cb-bsmc", "bb-bsmc")], figs, f"{s}_fig{tag[1]}_", "commands")
        a = plot([csv[s, c] for c in ("bb-smc", "bb-bsmc")], figs, f"{s}_fig{tag[2]}a_", "thrust_torque")
        b = plot([csv[s, c] for c in ("bb-sat", "bb-bsmc")], figs, f"{s}_fig{tag[2]}b_", "thrust_torque")
        figure_md.append(f"""### {s.capitalize()} ([P] Fig. {tag[0]}-{tag[2]})

![trajectory, all pairs]({t[0]})
![velocity and acceleration commands: CB+SAT, CB+BSMC, BB+BSMC ([P] Fig. {tag[1]})]({c5[0]})
![thrust and torques: BB+SMC against BB+BSMC ([P] Fig. {tag[2]}a)]({a[0]})
![thrust and torques: BB+SAT against BB+BSMC ([P] Fig. {tag[2]}b)]({b[0]})
""")
    zoom_md = []
    for tag, pairs in (("a", ("bb-smc", "bb-bsmc")), ("b", ("bb-sat", "bb-bsmc"))):
        z = plot([zoom[c] for c in pairs], figs, f"undisturbed_fig6{tag}_zoom_", "thrust_torque")
        zoom_md.append(f"![first {ZOOM_DURATION_S:g} s at every control sample: {' against '.join(pairs)}]({z[0]})")
    dist = plot([csv["disturbed", "bb-bsmc"]], figs, "fig7_", "disturbance")
    rate_study_figure(sweep, figs / "rate_study.png")

    doc = f"""# Results: [P] Sec. 4, reproduced and checked

Generated by `scripts/reproduce.sh` (which calls `scripts/reproduce.py`); do not edit by hand. Every
figure and number below comes from `bioquad_sim` runs of this commit. They are deterministic: the same
binary gives the same numbers. The preset is `paper` ([P] Table 1 and 2 with the errata of
`docs/paper-notes.md`). The literal pairs run at the preset's {whole(q['control_rate_hz'])} Hz, and the `fbsmc` pairs at the rate
given. Metric definitions are in `docs/simulator.md`. The scenarios are `undisturbed` ([P] Sec. 4.1) and
`disturbed` ([P] Sec. 4.2, the staircase of `docs/simulator.md`), {fmt(dumped['undisturbed']['duration_s'])} s and
{fmt(dumped['disturbed']['duration_s'])} s. Limits (docs/controllers.md, "Limits"): every pair of [P]'s laws, in every
section, flies at [P]'s thrust-vector limits ({limits.describe(limits.common_limits(dumped['disturbed']))}, paper-notes C4, C5), the common
set, with every loop at its control rate; the baselines with limits of their own fly at those and at the
common set, side by side, in "Every controller on [P]'s scenarios", and `px4` at PX4's own loop rates too.

## Metrics, undisturbed ([P] Sec. 4.1)

{metrics_table([(c, main_runs['undisturbed', c]) for c in LITERAL])}

## Metrics, disturbed ([P] Sec. 4.2)

{metrics_table([(c, main_runs['disturbed', c]) for c in LITERAL])}

## [P]'s claims, checked

{claims(main_runs, fw, q)}
{rate_section(sweep, q)}
{firmware_section(main_runs, fw, q)}
{robustness_section(main_runs, fw, robust, q, qd)}
{controllers_section(names, main_runs, fw, ctl, cut, q, dumped)}
{px4_md}
## Figures

The full-length figures are logged at {CSV_LOG_RATE_HZ} Hz. That aliases SMC's ±k_s alternation, one flip per
{PAPER_RATE_HZ} Hz control step, into what looks like a constant offset. The chattering metrics above are computed at every control
sample. The two zoomed figures show the first {ZOOM_DURATION_S:g} s at every control sample, where the chattering is visible.

{chr(10).join(figure_md)}
### Torque at every control sample ([P] Fig. 6, first {ZOOM_DURATION_S:g} s)

{chr(10).join(zoom_md)}

### Disturbance ([P] Fig. 7)

![disturbance]({dist[0]})

## The `paper` preset stays faithful

All of the above uses the `paper` preset: every value of [P] Table 1 and Table 2, with only the errata of
`docs/paper-notes.md` (E1-E12) and the documented choices for values [P] does not give (C1-C13). The
firmware-rate pairs use the same gains. Their own gains (C14) are `RateParams::fbsmc` (`FbsmcGains`), apart from BSMC's.
The `firmware` preset differs from `paper` only in its control rate ({FW_RATE_HZ} Hz).
"""
    controllers = args.docs / "controllers.md"
    if controllers.exists():  # the sentence of its "Limits" section on PX4's command limits, from these flights
        text = controllers.read_text()
        b, e = PX4_BLOCK
        if b in text and e in text:
            controllers.write_text(re.sub(re.escape(b) + ".*?" + re.escape(e), lambda _: f"{b}\n{px4_sentence}\n{e}",
                                          text, flags=re.S))
    (args.docs / "results.md").write_text(doc)
    print(args.docs / "results.md")


if __name__ == "__main__":
    main()
