#!/usr/bin/env python3
"""bioquad_campaign --engine batch (docs/campaign.md, "Engines"): the same rows for any --threads, --shard and
--resume (byte for byte after merge), every row equal to the scalar engine's run of the same flights (its
text exactly, its numbers to docs/batch.md's bound), faulted drones reported as the scalar campaign reports
them, the engine column, fallback to the simulator for what the engine refuses, trajectories (of the failed
flights and of all), bad input.

usage: test_campaign_batch_cli.py BIOQUAD_CAMPAIGN"""
import csv
import math
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

from campaign_cli_support import CampaignCliCase, run

CAMPAIGN = sys.argv[1]
del sys.argv[1:2]

# The disturbed helix (its start 8 m off), a heavier or lighter vehicle, position noise, a tracking limit
# just above the start's error and a tilt limit: some flights of bb-fbsmc and cb-sat fault, most complete;
# bbi-fbsmc brings its disturbance estimate, lee and px4 their laws on SO(3). About half of the flights have
# rotor drag, which the batched engine does not fly: the engine refuses those and the simulator flies them.
SPEC = """schema_version = 1
name = "batch-cli"
scenario = "disturbed"
flights = 10
seed = 11
duration_s = 2
control_rate_hz = 1000
controllers = ["bb-fbsmc", "cb-sat", "bbi-fbsmc", "lee", "px4"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.5
max = 1.5
apply = "relative"
[[vary]]
key = "limits.tracking_error_max_m"
distribution = "uniform"
min = 8.1
max = 9
[[vary]]
key = "noise.position_m[0]"
distribution = "uniform"
min = 0
max = 0.01
[[vary]]
key = "drag.rotor_drag_xy_Nspm"
distribution = "choice"
values = [0, 0.01]
"""

# docs/batch.md: the batched engine's metrics equal the single-drone simulator's to 1e-9 relative.
BOUND = 1e-9

# The robustness campaign (docs/campaign.md) and its slice, shard 1/500 (scripts/bench_batch.sh's): every
# pair of bioquad_sim --list on the gusty helix with motor lag, noise and a varied gust. In the test it is
# flown for 3 s with the gust moved into them (it starts in [0.5, 2] s instead of [21, 26] s).
ROBUSTNESS = Path(__file__).resolve().parents[2] / "examples" / "campaigns" / "robustness.toml"
# the pairs the batched engine flies: every pair of bioquad_sim --list
PAIRS = ({f"{p}-{r}" for p in ("cb", "bb", "bbi") for r in ("smc", "sat", "bsmc", "fbsmc", "lee")} |
         {"lee", "px4", "lee-indi", "px4-indi"})


def table(path):
    lines = [l for l in Path(path).read_text().splitlines() if not l.startswith("#")]
    return {(r["flight"], r["controller"]): r for r in csv.DictReader(lines)}


class BatchCampaignCli(CampaignCliCase):
    CAMPAIGN = CAMPAIGN

    def setUp(self):
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        self.dir = Path(tmp.name)
        self.spec = self.dir / "c.toml"
        self.spec.write_text(SPEC)

    def campaign(self, *args):
        r = run(CAMPAIGN, *args, *([] if args[0] == "merge" else ["--quiet"]))
        self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def test_same_rows_for_any_threads_shards_and_resume(self):
        one, two = self.dir / "one.csv", self.dir / "two.csv"
        self.campaign(self.spec, "--engine", "batch", "--threads", "1", "--out", one)
        self.campaign(self.spec, "--engine", "batch", "--threads", "2", "--out", two)
        shards = []
        for k in (1, 2, 3):
            shards.append(self.dir / f"s{k}.csv")
            self.campaign(self.spec, "--engine", "batch", "--threads", "2", "--shard", f"{k}/3", "--out", shards[-1])
        # a run that flew only the odd flights: --resume flies the even ones, in other lane groups (beside
        # other drones) than the first run's
        resumed = self.dir / "resumed.csv"
        resumed.write_text("".join(l for l in one.read_text().splitlines(keepends=True)
                                   if not l[0].isdigit() or int(l.split(",")[0]) % 2 == 1))
        self.campaign(self.spec, "--engine", "batch", "--threads", "2", "--resume", "--out", resumed)
        merged = []
        for name, files in (("m1", [one]), ("m2", [two]), ("m3", shards[::-1]), ("m4", [resumed])):
            merged.append(self.dir / f"{name}.csv")
            self.campaign("merge", "--out", merged[-1], *files)
        for m in merged[1:]:
            self.assertEqual(m.read_bytes(), merged[0].read_bytes(), m.name)
        self.assertIn("# engine=batch\n", merged[0].read_text())

    def test_rows_equal_the_scalar_engines(self):
        scalar, batch = self.dir / "scalar.csv", self.dir / "batch.csv"
        self.campaign(self.spec, "--out", scalar)
        self.campaign(self.spec, "--engine", "batch", "--out", batch)
        s, b = table(scalar), table(batch)
        self.assertEqual(s.keys(), b.keys())
        self.assertEqual(len(s), 50)
        self.assertNotIn("engine", next(iter(s.values())))
        statuses, engines = set(), set()
        for key, row in b.items():
            drag = float(row["drag.rotor_drag_xy_Nspm"]) > 0
            self.assertEqual(row.pop("engine"), "scalar" if drag else "batch", key)
            engines.add(drag)
            statuses.add((key[1], row["status"]))
            for col, want in s[key].items():
                got = row[col]
                if col in ("controller", "reason", "status", "pass", "fault_cause", "samples", "noise_seed") or want == "":
                    self.assertEqual(got, want, (key, col))  # the same sample, the same one-line reason
                else:
                    x, y = float(want), float(got)
                    self.assertLessEqual(abs(x - y), BOUND * max(abs(x), 1e-12), (key, col, want, got))
        self.assertEqual(engines, {True, False})  # both engines flew rows of the same campaign
        # faults are masked per drone: a pair's faulted and complete flights share lane groups
        for pair in ("bb-fbsmc", "cb-sat"):
            self.assertIn((pair, "fault"), statuses)
            self.assertIn((pair, "complete"), statuses)

    def test_robustness_slice_rows_equal_the_scalar_engines(self):
        text = ROBUSTNESS.read_text()
        self.assertIn("min = 21\nmax = 26", text)
        base = ROBUSTNESS.parent / "gusty_helix.toml"
        # the same campaign on a base scenario whose first initial rotor speed is one ulp higher
        speeds = "initial_speed_radps = [390.3,"
        self.assertIn(speeds, base.read_text())
        nudged_base = self.dir / "gusty_helix_nudged.toml"
        nudged_base.write_text(base.read_text().replace(speeds, f"initial_speed_radps = [{math.nextafter(390.3, 400)!r},"))
        specs = {}
        for name, scenario in (("robustness", base), ("nudged", nudged_base)):
            specs[name] = self.dir / f"{name}.toml"
            specs[name].write_text(text.replace('scenario = "gusty_helix.toml"', f'scenario = "{scenario}"')
                                   .replace("flights = 1000\n", "flights = 1000\nduration_s = 3\n")
                                   .replace("min = 21\nmax = 26", "min = 0.5\nmax = 2"))
        spec = specs["robustness"]
        scalar, batch, nudged = self.dir / "scalar.csv", self.dir / "batch.csv", self.dir / "nudged.csv"
        self.campaign(spec, "--shard", "1/500", "--threads", "2", "--out", scalar, "--trajectories", "all")
        self.campaign(spec, "--shard", "1/500", "--threads", "2", "--engine", "batch", "--out", batch,
                      "--trajectories", "all")
        self.campaign(specs["nudged"], "--shard", "1/500", "--threads", "2", "--out", nudged)
        s, b, n = table(scalar), table(batch), table(nudged)
        self.assertEqual(s.keys(), b.keys())
        self.assertEqual(len(s), 38)  # flights 0 and 1 of each of the 19 pairs

        def moved(x, y):
            """The largest relative change of row x's numbers in row y."""
            worst = 0.0
            for col, want in x.items():
                try:
                    a, c = float(want), float(y[col])
                except ValueError:
                    continue
                worst = max(worst, abs(a - c) / max(abs(a), 1e-12))
            return worst
        # Not every flight of the slice converges within its 3 s: the literal BSMC pairs at 5 kHz start 8 m off
        # and ride the rotor limits, and so do some INDI flights with a slow motor. On such a flight one ulp on
        # an initial rotor speed moves the scalar engine's own numbers by up to 1e-2 relative, and no bound
        # between the engines can hold (docs/batch.md): those rows must have the same samples and outcome only.
        sensitive = {key for key in s if moved(s[key], n[key]) > 1e-10}
        self.assertIn(("0", "cb-bsmc"), sensitive)  # the case this comment describes exists
        self.assertLessEqual(len(sensitive), 10, sorted(sensitive))  # and most rows are held to the bound
        for key, row in b.items():
            # each row says which engine flew it: the batched engine its pairs, the simulator the others
            engine = row.pop("engine")
            self.assertEqual(engine, "batch" if key[1] in PAIRS else "scalar", key)
            if engine == "scalar":
                self.assertEqual(row, s[key], key)
                continue
            for col, want in s[key].items():
                got = row[col]
                if col in ("controller", "reason", "status", "pass", "fault_cause", "samples", "noise_seed") or want == "":
                    self.assertEqual(got, want, (key, col))
                elif key not in sensitive:
                    x, y = float(want), float(got)
                    self.assertLessEqual(abs(x - y), BOUND * max(abs(x), 1e-12), (key, col, want, got))
            if key in sensitive:
                continue
            # and its trajectory: the plant's rotor speeds (the lag's states) and the disturbances as the plant
            # is given them (the gust at each sample), as the simulator writes them
            name = f"flight{key[0]}_{key[1]}.csv"
            a = (self.dir / "scalar.csv.trajectories" / name).read_text().splitlines()
            t = (self.dir / "batch.csv.trajectories" / name).read_text().splitlines()
            self.assertEqual(len(a), len(t), name)
            header = next(l for l in a if l.startswith("t,")).split(",")
            columns = [header.index(c) for c in ("w1", "w2", "w3", "w4", "dv_x", "dv_y", "dv_z")]
            gust = 0.0
            for la, lt in zip(a, t):
                if not la[:1].isdigit():
                    continue
                x, y = la.split(","), lt.split(",")
                for j in columns:
                    self.assertTrue(math.isclose(float(x[j]), float(y[j]), rel_tol=1e-6, abs_tol=1e-9),
                                    (name, header[j], x[0], x[j], y[j]))
                gust = max(gust, abs(float(x[header.index("dv_x")])))
            if row["status"] == "complete":
                self.assertGreater(gust, 1e-3, name)  # the gust is in the flight

    def test_trajectories_of_failed_flights(self):
        for engine in ("scalar", "batch"):
            self.campaign(self.spec, "--engine", engine, "--out", self.dir / f"{engine}.csv", "--trajectories", "failed")
        rows = table(self.dir / "batch.csv")
        failed = {f"flight{f}_{c}.csv" for (f, c), r in rows.items() if r["pass"] == "false"}
        self.assertGreater(len(failed), 0)
        for engine in ("scalar", "batch"):
            files = {p.name for p in (self.dir / f"{engine}.csv.trajectories").glob("*.csv")}
            self.assertEqual(files, failed, engine)
        # every trajectory, written in the lane groups themselves: a failed flight's is byte for byte the
        # one written by flying it again alone
        self.campaign(self.spec, "--engine", "batch", "--out", self.dir / "all.csv", "--trajectories", "all")
        every = {p.name: p.read_bytes() for p in (self.dir / "all.csv.trajectories").glob("*.csv")}
        self.assertEqual(set(every), {f"flight{f}_{c}.csv" for f, c in rows})
        for name in failed:
            self.assertEqual(every[name], (self.dir / "batch.csv.trajectories" / name).read_bytes(), name)
        for name in failed:  # the same samples to the end, the same numbers to the bound
            a = (self.dir / "scalar.csv.trajectories" / name).read_text().splitlines()
            b = (self.dir / "batch.csv.trajectories" / name).read_text().splitlines()
            self.assertEqual(len(a), len(b), name)
            for la, lb in zip(a, b):
                if la.startswith("#") or not la[:1].isdigit() and not la[:1] == "-":
                    continue
                for x, y in zip(map(float, la.split(",")), map(float, lb.split(","))):
                    self.assertTrue(math.isclose(x, y, rel_tol=1e-6, abs_tol=1e-9), (name, x, y))

    def test_bad_input_is_one_line_and_exit_2(self):
        out = self.dir / "rows.csv"
        self.bad([self.spec, "--engine", "turbo", "--out", out], ["--engine", "'turbo'", "scalar or batch"])
        adams = self.dir / "adams.toml"  # CVODE's Adams method: the single-drone simulator's only
        adams.write_text(SPEC.replace("control_rate_hz = 1000\n", 'control_rate_hz = 1000\nintegrator = "adams"\n'))
        self.bad([adams, "--engine", "batch", "--out", out], ["--engine batch", "no flight", "adams"])
        self.assertFalse(out.exists())
        self.campaign(self.spec, "--out", out)
        self.bad([self.spec, "--engine", "batch", "--resume", "--out", out], ["--resume", "--engine scalar"])


if __name__ == "__main__":
    unittest.main()
