"""scripts/campaign_doc.py limits' two campaign files fly the robustness campaign's own flights: at the
baselines' own limits the rows equal the campaign's rows of those pairs, metric for metric, and at the
common limits every row carries the common values ([P]'s, read from the scenario) in its sampled columns.
Two flights (shard 1/500; one under the sanitizers), with the standard library only.

Usage: test_campaign_limits.py BIOQUAD_CAMPAIGN
"""
import os
import subprocess
import sys
import tempfile
import tomllib
import types
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import campaign_doc  # noqa: E402
import limits  # noqa: E402

CAMPAIGN = None
SPEC = ROOT / "examples" / "campaigns" / "robustness.toml"
# Two flights of each controller (shard 1/500); one under the sanitizers (asan preset), ten times slower.
FLIGHTS = 1 if os.environ.get("BIOQUAD_SANITIZED") == "1" else 2
SHARD = f"1/{1000 // FLIGHTS}"


def fly(spec, out):
    subprocess.run([CAMPAIGN, str(spec), "--threads", "2", "--shard", SHARD, "--out", str(out), "--quiet"],
                   check=True, timeout=600)
    with open(out) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].rstrip("\n").split(",")
    rows = {}
    for line in lines[1:]:
        fields = line.rstrip("\n").split(",")[:len(head) - 1]  # the quoted reason last
        row = dict(zip(head, fields))
        rows[row["flight"], row["controller"]] = row
    return head, rows


class CampaignLimits(unittest.TestCase):
    def test_position_law_is_the_first_part_of_the_name(self):
        for name, table in (("px4", "px4_position.limits"), ("px4-indi", "px4_position.limits"),
                            ("lee", "geometric_position.limits"), ("lee-indi", "geometric_position.limits"),
                            ("bbi-lee", "position"), ("cb-lee", "position"), ("bb-fbsmc", "position")):
            self.assertEqual(limits.own_table(name), table, name)
            self.assertEqual(limits.has_own_table(name), table != "position", name)

    def test_same_flights_both_ways(self):
        with tempfile.TemporaryDirectory() as d:
            a = types.SimpleNamespace(campaign=CAMPAIGN, spec=str(SPEC), out_dir=d)
            paths, scen, flown = campaign_doc.limits_specs(a)
            # PX4's 45 degrees are not [P]'s 60, for every pair whose position law is PX4's, whatever its
            # attitude law; [L]'s position law has [P]'s limits (it sets none), so lee and lee-indi do not differ
            self.assertEqual(sorted(flown["own"]), ["px4", "px4-indi"])
            self.assertEqual(flown["common"], flown["own"])
            self.assertEqual(flown["rates"], ["px4"])  # only px4 has every loop PX4's
            _, base = fly(SPEC, Path(d) / "base.csv")
            _, own = fly(paths["own"], Path(d) / "own.csv")
            head, common = fly(paths["common"], Path(d) / "common.csv")
            rhead, rates = fly(paths["rates"], Path(d) / "rates.csv")
        metrics = ["rms_position_error_after_transient_m", "max_position_error_m", "time_at_tilt_limit_s",
                   "time_at_rotor_limits_s", "samples", "status"]
        self.assertEqual(len(own), FLIGHTS * len(flown["own"]))
        for key, row in own.items():
            for m in metrics:
                self.assertEqual(row[m], base[key][m], f"{key} {m}")
        # the fixed entries come last: every draw of a flight is the campaign's
        for key, row in common.items():
            for col in ("vehicle.mass_kg", "motor.time_constant_s", "initial_state.p_W[0]", "noise_seed"):
                self.assertEqual(row[col], base[key][col], f"{key} {col}")
        # PX4's loop rates: the same draws, the loop rates in the sampled columns, 400 samples a second
        self.assertEqual(sorted(rates), [(str(f), "px4") for f in range(FLIGHTS)])
        for key, row in rates.items():
            for col in ("vehicle.mass_kg", "motor.time_constant_s", "initial_state.p_W[0]", "noise_seed"):
                self.assertEqual(row[col], base[key][col], f"{key} {col}")
            self.assertEqual(float(row["controller.attitude_rate_hz"]), 200)
            self.assertEqual(float(row["controller.position_rate_hz"]), 100)
            self.assertEqual(row["status"], "complete")
            self.assertEqual(int(row["samples"]) - 1, (int(base[key]["samples"]) - 1) * 400 // 1000)
        for c in flown["common"]:
            for k, v in limits.common_limits(scen[c]).items():
                column = f"controller.{limits.own_table(c)}.{k}"
                self.assertIn(column, head)
                for key, row in common.items():
                    self.assertEqual(float(row[column]), v, f"{key} {column}")
            # the tilt limit binds less at 60 degrees than at 45 in the first flight (its start offset)
            self.assertLess(float(common["0", c]["time_at_tilt_limit_s"]), float(own["0", c]["time_at_tilt_limit_s"]))


if __name__ == "__main__":
    CAMPAIGN = os.path.abspath(sys.argv.pop(1))
    unittest.main()
