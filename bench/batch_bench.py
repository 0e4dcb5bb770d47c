#!/usr/bin/env python3
"""The batched engine's benchmark, side by side in one run (scripts/bench_batch.sh, docs/benchmarks.md).

Measured, each as the median of --reps repetitions on this machine:
- the scalar campaign: bioquad_campaign on bench/campaign_bench.py's plain campaign ([P]'s disturbed helix,
  bb-fbsmc at 1 kHz, rk4, mass varied +-20 %), --threads 2, drone-steps per second;
- the same campaign through bioquad_campaign --engine batch (the campaign runner on the batched engine, every
  summary metric per drone, the rows file), --threads 2;
- the robustness slice, the work scripts/campaign_bench.sh measures (shard 1/500 of
  examples/campaigns/robustness.toml: every pair, noise, gust, motor lag, BSMC at 5 kHz), --threads 2, with
  --engine scalar and --engine batch, how many of its rows and drone-steps flew on lanes (any other falls
  back to the simulator), and the same campaign's shard 1/250 (4 flights of each pair: full lane groups);
- the batched engine alone on the same flights (bioquad_batch_bench), 1 and 2 threads;
- bioquad.gym.QuadrotorVectorEnv at 1024 drones, step() from Python with fixed actions, env-steps per second;
- crazyflow 0.4 in its own virtual environment (--crazyflow-python): its Gymnasium vector env at 1024 envs
  (gymnasium.make_vec("DroneReachPos-v0"), step() from Python), and its batched Sim at 1024 worlds (rk4 at
  1 kHz, attitude commands), both on the CPU;
- with valgrind: instructions per drone-step of the batched engine by part, and of the campaign on it by
  part (callgrind, the marginal cost: the difference of two runs of different lengths, so start-up cancels).
The figures go into docs/benchmarks.md between the batch-bench markers, with the issue's targets.
"""

import argparse
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import campaign_bench  # noqa: E402  (the plain campaign's spec and its throughput measurement)

BEGIN, END = "<!-- batch-bench:begin -->", "<!-- batch-bench:end -->"

VECTOR_ENV = r"""
import sys, time, statistics
import numpy as np
sys.path.insert(0, sys.argv[1])
import bioquad.gym
n, steps, reps = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
env = bioquad.gym.QuadrotorVectorEnv(n, duration=1e6, rate=1000.0)
env.reset(seed=0)
a = np.random.default_rng(0).uniform(-0.1, 0.1, size=(n, 4)).astype(np.float32)
rates = []
for _ in range(reps):
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(a)
    rates.append(n * steps / (time.perf_counter() - t0))
print(statistics.median(rates))
"""

CRAZYFLOW = r"""
import sys, time, statistics, warnings
warnings.filterwarnings("ignore")
import numpy as np, jax, jax.numpy as jnp, gymnasium
import crazyflow  # registers its environments
from crazyflow.sim import Sim
n, steps, reps = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
out = {}
env = gymnasium.make_vec("DroneReachPos-v0", num_envs=n, freq=500, device="cpu")
env.reset(seed=0)
a = jnp.asarray(np.tile(env.unwrapped.single_action_space.sample(), (n, 1)))
jax.block_until_ready(env.step(a)[0])  # compile
rates = []
for _ in range(reps):
    t0 = time.perf_counter()
    for _ in range(steps):
        obs = env.step(a)[0]
    jax.block_until_ready(obs)
    rates.append(n * steps / (time.perf_counter() - t0))
out["vector_env"] = statistics.median(rates)
sim = Sim(n_worlds=n, n_drones=1, control="attitude", integrator="rk4", freq=1000, attitude_freq=500, device="cpu")
cmd = jnp.zeros((n, 1, 4)).at[..., 3].set(0.3)
sim.attitude_control(cmd)
sim.step(10)
jax.block_until_ready(sim.data.states.pos)
rates = []
for _ in range(reps):
    t0 = time.perf_counter()
    sim.step(steps)
    jax.block_until_ready(sim.data.states.pos)
    rates.append(n * steps / (time.perf_counter() - t0))
out["sim"] = statistics.median(rates)
import json; print(json.dumps(out))
"""

# Callgrind parts of a batched run: inclusive instructions of these functions (demangled names).
PARTS = [
    ("plant", "bioquad::sim::(anonymous namespace)::integrate("),
    ("controller", "bioquad::LaneCascade<"),  # its update(), the largest of its members: the first listed
    ("mixer", "bioquad::mix<double, 4>("),
    ("reference", "bioquad::Helix<bioquad::Lane<double, 4> >::sample("),
    ("flight", "fly_group<"),  # bb-fbsmc's: the only pair flown
]


# Callgrind parts of bioquad_campaign --engine batch: the lane groups' flights, and the campaign runner
# around them.
CAMPAIGN_PARTS = [
    ("flight", "fly_group<"),  # bb-fbsmc's: the only pair flown
    ("plant", "bioquad::sim::(anonymous namespace)::integrate("),
    ("controller", "bioquad::LaneCascade<"),  # its update(), the largest of its members: the first listed
]


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def robustness_text(spec, duration=None):
    """The robustness campaign file's text with its scenario's path made absolute (to be written elsewhere),
    with duration its flights that long."""
    text = re.sub(r'^scenario = "([^"]*)"', lambda s: f'scenario = "{(spec.parent / s.group(1)).resolve()}"',
                  spec.read_text(), count=1, flags=re.M)
    if not re.search(r"^controllers = \[", text, flags=re.M) or not re.search(r"^flights = ", text, flags=re.M):
        sys.exit(f"batch_bench.py: error: {spec}: no controllers list or flights")
    if duration is not None:
        text = re.sub(r"^flights = ", f"duration_s = {duration}\nflights = ", text, count=1, flags=re.M)
    return text


# Callgrind parts of the robustness slice on bioquad_campaign --engine batch (inclusive, summed over the
# instantiations of each: one per pair).
ROBUSTNESS_PARTS = [
    ("lanes", "fly_group<"),
    ("noise", "LaneNoise::measure("),
    ("plant", "integrate_continuous("),
    ("controller", "bioquad::LaneCascade<"),
    ("fallback", "bioquad::sim::Simulator::run("),
]


def inclusive_costs(cmd, data):
    """cmd run under callgrind (its profile into data): the program's total instructions, and (inclusive
    instructions, function) for every function of callgrind_annotate's report."""
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={data}", *cmd],
                   capture_output=True, text=True, check=True)
    rep = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(data)],
                         capture_output=True, text=True).stdout
    total, functions = 0, []
    for line in rep.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(.*)", line)
        if not m:
            continue
        ir, name = int(m.group(1).replace(",", "")), m.group(2)
        if "PROGRAM TOTALS" in name:
            total = ir
        else:
            functions.append((ir, name))
    return total, functions


def callgrind_robustness(campaign, spec, tmp, shards):
    """Marginal instructions per drone-step of the robustness campaign on --engine batch (one thread) by part:
    two runs with its flights cut to 1 s and 2 s, their difference; for each shard of `shards` (the slice,
    and the shard with full lane groups)."""
    if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
        return None
    out = {}
    for shard in shards:
        runs = []
        for seconds in (1, 2):
            tag = f"{shard.replace('/', '_')}_{seconds}"
            file, rows, data = (tmp / f"cgr_{tag}.{ext}" for ext in ("toml", "csv", "out"))
            file.write_text(robustness_text(spec, seconds))
            rows.unlink(missing_ok=True)
            total, functions = inclusive_costs([str(campaign), str(file), "--out", str(rows), "--quiet", "--threads",
                                                "1", "--shard", shard, "--engine", "batch"], data)
            costs = dict.fromkeys([k for k, _ in ROBUSTNESS_PARTS], 0)
            costs["total"] = total
            for ir, name in functions:
                for part, function in ROBUSTNESS_PARTS:
                    if function in name and (part != "controller" or "::update(" in name):
                        costs[part] += ir
            runs.append((sum(int(row["samples"]) for row in rows_of(rows)), costs))
        (s1, c1), (s2, c2) = runs
        per = {k: (c2[k] - c1[k]) / (s2 - s1) for k in c1}
        per["rest"] = per["lanes"] - per["plant"] - per["controller"] - per["noise"]
        per["runner"] = per["total"] - per["lanes"] - per["fallback"]
        out[shard] = per
    return out


def robustness(exe, spec, tmp, reps, shard, full_shard):
    """The robustness slice with both engines and the rows and drone-steps that flew on lanes; and the
    campaign's shard full_shard (full lane groups) with the batched engine (the campaign file copied into tmp,
    its scenario's path made absolute)."""
    copy = tmp / "robustness.toml"
    copy.write_text(robustness_text(spec))
    r = {"shard": shard, "full_shard": full_shard}
    for key, which, engines in (("slice", shard, ("scalar", "batch")), ("full", full_shard, ("batch",))):
        for engine in engines:
            out = tmp / f"rob_{key}_{engine}.csv"
            r[f"{key}_{engine}"] = campaign_bench.throughput(
                exe, copy, out, reps, ["--threads", "2", "--shard", which, "--engine", engine])
            rows = rows_of(out)
            lanes = [row for row in rows if row.get("engine") == "batch"]
            r[f"{key}_{engine}"]["rows_on_lanes"] = len(lanes)
            r[f"{key}_{engine}"]["drone_steps_on_lanes"] = sum(int(row["samples"]) for row in lanes)
            r[f"{key}_{engine}"]["controllers"] = len({row["controller"] for row in rows})
    return r


def batch(exe, flights, duration, reps, threads):
    out = subprocess.run([str(exe), "--flights", str(flights), "--duration", str(duration), "--reps", str(reps),
                          "--threads", str(threads)], capture_output=True, text=True, check=True).stdout
    return json.loads(out.splitlines()[-1])


def callgrind(exe, tmp, campaign=None):
    """Marginal instructions per drone-step by part: two runs (8 flights of 1 s and of 2 s), their difference;
    of bioquad_batch_bench, or with campaign (bioquad_campaign) of the plain campaign on the batched engine."""
    if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
        return None
    runs = []
    parts = CAMPAIGN_PARTS if campaign else PARTS
    for seconds in (1, 2):
        data = tmp / f"cg{seconds}.out"
        if campaign:
            spec = tmp / f"cg{seconds}.toml"
            spec.write_text(campaign_bench.PLAIN.format(flights=8, duration=seconds))
            rows = tmp / f"cg{seconds}.csv"
            if rows.exists():
                rows.unlink()
            cmd = [str(campaign), str(spec), "--out", str(rows), "--quiet", "--threads", "1", "--engine", "batch"]
        else:
            cmd = [str(exe), "--flights", "8", "--duration", str(seconds), "--reps", "1"]
        total, functions = inclusive_costs(cmd, data)
        costs = {"total": total}
        for ir, name in functions:
            for key, function in parts:
                if function in name and key not in costs:
                    costs[key] = ir
        runs.append((8 * 1000 * seconds, costs))
    (s1, c1), (s2, c2) = runs
    per = {k: (c2.get(k, 0) - c1.get(k, 0)) / (s2 - s1) for k in ["total"] + [p[0] for p in parts]}
    if campaign:
        per["rest"] = per["flight"] - per["plant"] - per["controller"]
        per["runner"] = per["total"] - per["flight"]
    else:
        per["rest"] = per["flight"] - per["plant"] - per["controller"] - per["reference"]
    return per


def fmt(x):
    return f"{x / 1e6:.2f} M" if x >= 1e6 else f"{x / 1e3:.1f} k"


def markdown(r):
    scalar, b1, b2, bc = r["scalar_campaign"], r["batch_1"], r["batch_2"], r["batch_campaign"]
    env, cf = r.get("vector_env"), r.get("crazyflow") or {}
    campaign = bc["drone_steps_per_s_median"]
    lines = [BEGIN, "",
             f"Measured by `scripts/bench_batch.sh` at commit `{r['commit']}` (medians of {r['reps']} runs, "
             f"{r['flights']} flights of {r['duration_s']:g} s; the machine of \"Machine\" above, shared: load average "
             f"{r['load_average']:.2f} at the end of the run; lanes built "
             + ("with `-DBIOQUAD_LANE_AVX2=ON`" if r["lane_avx2"] else "without AVX2, in SSE2 halves") + ").", "",
             "| what | bioquad scalar | bioquad batched | crazyflow 0.4 (CPU, same run) |", "|---|---|---|---|",
             f"| campaign on the batched engine, plain helix, bb-fbsmc, 1 kHz rk4 (drone-steps/s): "
             f"`bioquad_campaign --threads 2`, `--engine scalar` and `--engine batch` | "
             f"{fmt(scalar['drone_steps_per_s_median'])} | {fmt(campaign)} | "
             + (f"batched `Sim`, 1024 worlds, rk4 at 1 kHz: {fmt(cf['sim'])}" if "sim" in cf else "not measured") + " |",
             f"| the same flights on the batched engine alone (`run_batch`: no rows file, no campaign runner) | - | "
             f"{fmt(b1['drone_steps_per_s_median'])} (1 thread), {fmt(b2['drone_steps_per_s_median'])} (2 threads) | - |",
             *robustness_rows(r.get("robustness")),
             f"| vector env, 1024 drones, `step()` from Python (env-steps/s) | - | "
             + (f"{fmt(env)}" if env else "not measured") + " | "
             + (f"`DroneReachPos-v0`, 1024 envs: {fmt(cf['vector_env'])}" if "vector_env" in cf else "not measured") + " |",
             ""]
    rob = r.get("robustness")
    targets = [
        ("campaign on the batched engine, plain helix, bb-fbsmc, 1 kHz rk4", campaign, 8e6, "drone-steps/s"),
        *([("campaign on the batched engine, robustness slice", rob["slice_batch"]["drone_steps_per_s_median"], 4e6,
            "drone-steps/s")] if rob else []),
        ("vector env, 1024 drones, step() from Python", env or 0, 3e6, "env-steps/s"),
    ]
    lines += ["Targets of the batched engine:", "", "| target | measured | met? |", "|---|---|---|"]
    for name, got, want, unit in targets:
        verdict = "**met**" if got >= want else f"not met: {got / want:.0%} of it"
        lines.append(f"| {name} >= {fmt(want)} {unit} | {fmt(got)} | {verdict} |")
    if env and "vector_env" in cf:
        ratio = env / cf["vector_env"]
        lines.append(f"| vector env >= 3x crazyflow's CPU vector env | {ratio:.1f}x | "
                     + ("**met**" if ratio >= 3 else "not met") + " |")
    cg = r.get("callgrind")
    if cg:
        lines.append(f"| instructions per drone-step, plain <= 1,500 | {cg['total']:,.0f} | "
                     + ("**met**" if cg["total"] <= 1500 else f"not met: {cg['total'] / 1500:.1f}x") + " |")
        lines += ["", "Where the instructions of a batched drone-step go (callgrind, one thread, the marginal cost "
                  "of a drone-step: two runs of 8 flights of 1 s and 2 s, their difference):", "",
                  "| part | instructions per drone-step |", "|---|---|"]
        for key, label in [("controller", "controller (LaneCascade::update: bb-fbsmc and the mixer)"),
                           ("mixer", "  of which the mixer"),
                           ("plant", "plant (integrate: the engine's RK4, 4 right-hand sides)"), ("reference", "reference (helix)"),
                           ("rest", "rest of the flight: metrics, limits, disturbance steps"
                                    + ("" if cg.get("reference") else ", the helix (inlined)")),
                           ("total", "total")]:
            if key == "reference" and not cg.get(key):
                continue
            lines.append(f"| {label} | {cg.get(key, 0):,.0f} |")
        cc = r.get("callgrind_campaign")
        if cc:
            lines += ["", "Where the instructions of a drone-step of the campaign on the batched engine go "
                      "(`bioquad_campaign --engine batch --threads 1`, measured the same way):", "",
                      "| part | instructions per drone-step |", "|---|---|"]
            for key, label in [("controller", "controller (LaneCascade::update)"), ("plant", "plant (integrate)"),
                               ("rest", "rest of the lane groups' flights: every summary metric, limits, helix"),
                               ("runner", "campaign runner outside the flights: rows, scenarios, threads"),
                               ("total", "total")]:
                lines.append(f"| {label} | {cc.get(key, 0):,.0f} |")
        if r.get("scalar_instructions"):
            lines += ["", f"The scalar engine's plain drone-step, for comparison: {r['scalar_instructions']:,.0f} "
                      "instructions (docs/campaign_bench.json, scripts/campaign_bench.sh's callgrind run)."]
    lines += ["", *robustness_note(rob, r.get("callgrind_robustness")), END]
    return "\n".join(lines)


def robustness_rows(rob):
    if not rob:
        return []
    sl, fl = rob["slice_batch"], rob["full_batch"]
    return [f"| campaign, robustness slice (shard {rob['shard']} of `examples/campaigns/robustness.toml`: every pair, "
            f"noise, gust, motor lag, BSMC at 5 kHz; {sl['rows']} rows of 30 s), `--threads 2`, `--engine scalar` and "
            f"`--engine batch` | {fmt(rob['slice_scalar']['drone_steps_per_s_median'])} | "
            f"{fmt(sl['drone_steps_per_s_median'])}: {sl['rows_on_lanes']} of its {sl['rows']} rows and "
            f"{sl['drone_steps_on_lanes'] / sl['drone_steps']:.0%} of its drone-steps on lanes | - |",
            f"| the same campaign's shard {rob['full_shard']} ({fl['rows']} rows: "
            f"{fl['rows'] // fl['controllers']} flights of each pair, full lane groups), `--engine batch` | - | "
            f"{fmt(fl['drone_steps_per_s_median'])} | - |"]


def robustness_note(rob, cg=None):
    """Where the robustness slice's time goes on the batched engine: how full its lane groups are, and with cg
    (callgrind_robustness) its instructions by part, beside those of the shard with full lane groups."""
    if not rob:
        return []
    sl, fl = rob["slice_batch"], rob["full_batch"]
    per_pair = sl["rows"] // sl["controllers"]
    lines = [f"The slice holds {per_pair} flights of each pair, so a lane group flies {min(per_pair, 4)} drones in its "
             f"4 lanes: {min(per_pair, 4) / 4:.0%} of every lane operation's work is a drone's. Shard "
             f"{rob['full_shard']} of the same campaign fills them ({min(fl['rows'] // fl['controllers'], 4)} drones "
             f"per group): {fmt(fl['drone_steps_per_s_median'])} drone-steps/s against the slice's "
             f"{fmt(sl['drone_steps_per_s_median'])} in the same run."]
    if sl["rows_on_lanes"] < sl["rows"]:
        lines[0] += (f" {sl['rows'] - sl['rows_on_lanes']} of the slice's rows fell back to the single-drone "
                     "simulator (docs/batch.md, \"What it flies\").")
    if cg:
        q, f = cg[rob["shard"]], cg[rob["full_shard"]]
        lines += ["", "Where the instructions of a drone-step of the robustness campaign on `--engine batch` go "
                  "(callgrind, one thread, the marginal cost: its flights cut to 1 s and 2 s, their difference), "
                  "for the slice and for the shard with full lane groups:", "",
                  f"| part | slice (shard {rob['shard']}) | full lane groups (shard {rob['full_shard']}) |",
                  "|---|---|---|"]
        for key, label in [("lanes", "the lane groups' flights"),
                           ("plant", "  plant (motor lag, gust: integrate_continuous)"),
                           ("controller", "  controllers (LaneCascade::update)"),
                           ("noise", "  sensor noise (LaneNoise::measure: the drones' streams and Box-Muller in lanes)"),
                           ("rest", "  rest: metrics, limits, helix"),
                           ("fallback", "flights on the single-drone simulator"),
                           ("runner", "campaign runner outside the flights"), ("total", "total")]:
            # (a marginal cost below zero is the measurement's noise: 0)
            lines.append(f"| {label} | {max(q[key], 0):,.0f} | {max(f[key], 0):,.0f} |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, help="the build tree (bioquad_campaign, bioquad_batch_bench, python/)")
    ap.add_argument("--crazyflow-python", help="python of a venv with crazyflow 0.4 (skipped if missing)")
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--duration", type=float, default=10)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--env-steps", type=int, default=200)
    ap.add_argument("--robustness", help="examples/campaigns/robustness.toml: also measure its slice")
    ap.add_argument("--robustness-shard", default="1/500", help="the robustness slice (scripts/campaign_bench.sh's)")
    ap.add_argument("--robustness-full-shard", default="1/250",
                    help="a shard of the same campaign whose lane groups are full (4 flights of each pair)")
    ap.add_argument("--callgrind", action="store_true")
    ap.add_argument("--doc", help="docs/benchmarks.md: replace the batch-bench section")
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--commit", default="?")
    a = ap.parse_args()
    build = Path(a.build)
    r = {"commit": a.commit, "reps": a.reps, "flights": a.flights, "duration_s": a.duration}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = tmp / "plain.toml"
        spec.write_text(campaign_bench.PLAIN.format(flights=a.flights, duration=a.duration))
        r["scalar_campaign"] = campaign_bench.throughput(build / "apps" / "bioquad_campaign", spec, tmp / "plain.csv",
                                                         a.reps, ["--threads", "2"])
        r["batch_campaign"] = campaign_bench.throughput(build / "apps" / "bioquad_campaign", spec,
                                                        tmp / "plain_batch.csv", a.reps,
                                                        ["--threads", "2", "--engine", "batch"])
        if a.robustness:
            r["robustness"] = robustness(build / "apps" / "bioquad_campaign", Path(a.robustness).resolve(), tmp, a.reps,
                                         a.robustness_shard, a.robustness_full_shard)
        exe = build / "src" / "sim" / "batch" / "bioquad_batch_bench"
        r["batch_1"] = batch(exe, a.flights, a.duration, a.reps, 1)
        r["batch_2"] = batch(exe, a.flights, a.duration, a.reps, 2)
        pyexe = sys.executable
        env = subprocess.run([pyexe, "-c", VECTOR_ENV, str(build / "python"), "1024", str(a.env_steps), str(a.reps)],
                             capture_output=True, text=True)
        if env.returncode == 0:
            r["vector_env"] = float(env.stdout.split()[-1])
        else:
            print("batch_bench.py: the vector env was not measured:", env.stderr.strip()[-300:], file=sys.stderr)
        if a.crazyflow_python and Path(a.crazyflow_python).exists():
            cf = subprocess.run([a.crazyflow_python, "-c", CRAZYFLOW, "1024", str(a.env_steps), str(a.reps)],
                                capture_output=True, text=True)
            if cf.returncode == 0:
                r["crazyflow"] = json.loads(cf.stdout.strip().splitlines()[-1])
            else:
                print("batch_bench.py: crazyflow was not measured:", cf.stderr.strip()[-500:], file=sys.stderr)
        if a.callgrind:
            r["callgrind"] = callgrind(exe, tmp)
            r["callgrind_campaign"] = callgrind(exe, tmp, build / "apps" / "bioquad_campaign")
            if a.robustness:
                r["callgrind_robustness"] = callgrind_robustness(
                    build / "apps" / "bioquad_campaign", Path(a.robustness).resolve(), tmp,
                    [a.robustness_shard, a.robustness_full_shard])
    r["load_average"] = os.getloadavg()[0]
    scalar_json = Path(__file__).resolve().parent.parent / "docs" / "campaign_bench.json"
    if scalar_json.exists():
        cg = json.loads(scalar_json.read_text()).get("callgrind") or {}
        r["scalar_instructions"] = ((cg.get("plain") or {}).get("per_drone_step") or {}).get("total")
    cache = build / "CMakeCache.txt"
    r["lane_avx2"] = cache.exists() and "BIOQUAD_LANE_AVX2:BOOL=ON" in cache.read_text()
    text = markdown(r)
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps(r, indent=1) + "\n")
    if a.doc:
        doc = Path(a.doc).read_text()
        if BEGIN in doc and END in doc:
            doc = doc[: doc.index(BEGIN)] + text + doc[doc.index(END) + len(END):]
        else:
            doc = doc.rstrip("\n") + "\n\n## Batched engine (many drones per call)\n\n" + text + "\n"
        Path(a.doc).write_text(doc)


if __name__ == "__main__":
    main()
