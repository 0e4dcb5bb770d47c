#!/usr/bin/env python3
"""The Crazyflie controllers by name in bioquad_sim (docs/crazyflie.md, "In bioquad_sim, campaigns and Python").

Run: python3 tests/crazyflie/test_crazyflie_cli.py firmware|no-firmware /path/to/bioquad_sim
  firmware     a build with the firmware: cf-mellinger and cf-oot-bbi-fbsmc fly crazyflie_helix and track it,
               with the same CSV columns and summary metrics as a bioquad pair; a cf-* name the scenario
               cannot take is refused with one line and exit status 2
  no-firmware  a build without it: a cf-* name gets one line saying how to build the firmware in, exit 2
"""
import json
import math
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SIM = ""
SOURCE = Path(__file__).resolve().parents[2]
EXIT_USAGE = 2  # docs/simulator.md, "Exit status": what an unknown controller gets


def run(*args):
    return subprocess.run([SIM, *args], capture_output=True, text=True, timeout=600)


def helix_radius_m(scenario):
    text = run("--dump-scenario", scenario).stdout
    return float(re.search(r"^radius_m = ([0-9.eE+-]+)", text, re.M).group(1))


def fly(controller, *extra):
    r = run("--scenario", "crazyflie_helix", "--controller", controller, "--quiet", "--summary", "-", *extra)
    return r.returncode, json.loads(r.stdout) if r.stdout else None, r.stderr


class WithTheFirmware(unittest.TestCase):
    def test_the_firmwares_mellinger_and_bioquads_pair_in_its_slot_track_the_helix(self):
        # The bound: [P]'s tracking tube (0.1 m, docs/results.md) on its 8 m helix, carried to the Crazyflie's
        # helix by the scenarios' length rule (docs/crazyflie.md, "Scenarios"): 0.1 m x (1 m / 8 m).
        bound_m = 0.1 * helix_radius_m("crazyflie_helix") / helix_radius_m("undisturbed")
        self.assertAlmostEqual(bound_m, 0.0125)
        _, pair, _ = fly("bbi-fbsmc")
        for name in ("cf-mellinger", "cf-oot-bbi-fbsmc"):
            with self.subTest(name):
                status, s, err = fly(name)
                self.assertEqual(status, 0, err)
                self.assertEqual(s["controller"], name)
                self.assertEqual(s["status"], "complete")
                m = s["metrics"]
                self.assertLess(m["rms_position_error_after_transient_m"], bound_m)
                # it closed the helix's 1 m start offset
                self.assertGreater(m["max_position_error_m"], 0.9)
                self.assertLess(m["max_position_error_after_transient_m"], 0.1)
                # the summary carries the metrics a pair's does, the commands' and rotors' among them
                self.assertEqual(list(m), list(pair["metrics"]))
                for key in ("time_at_rotor_limits_s", "torque_total_variation_Nmps", "thrust_effort_N2s"):
                    self.assertTrue(math.isfinite(m[key]), key)

    def test_the_csv_has_a_pairs_columns_with_the_commands_and_rotor_speeds(self):
        def rows(controller):
            r = run("--scenario", "crazyflie_hover_step", "--controller", controller, "--quiet", "--out", "-",
                    "--duration", "2")
            self.assertEqual(r.returncode, 0, r.stderr)
            lines = [l for l in r.stdout.splitlines() if not l.startswith("#")]
            meta = [l for l in r.stdout.splitlines() if l.startswith("# controller=")]
            return lines[0].split(","), [dict(zip(lines[0].split(","), map(float, l.split(",")))) for l in lines[1:]], meta
        header, _, _ = rows("bb-fbsmc")
        cf_header, cf_rows, meta = rows("cf-pid")
        self.assertEqual(cf_header, header)
        self.assertEqual(meta, ["# controller=cf-pid"])
        last = cf_rows[-1]
        # at hover after the step: thrust near m g (0.029 kg), four rotor speeds inside the rotors' range
        self.assertAlmostEqual(last["thrust"], 0.029 * 9.81, delta=0.03)
        for i in range(1, 5):
            self.assertGreater(last[f"w{i}_c"], 0)
        # the firmware's controllers keep their intermediate commands inside: those columns are NaN
        self.assertTrue(math.isnan(last["phi_c"]))

    def test_a_scenario_the_firmwares_loop_cannot_fly_is_refused_with_one_line(self):
        for args, words in [
            (["--scenario", "undisturbed", "--controller", "cf-pid"], ["cf-pid", 'preset = "crazyflie"']),
            (["--scenario", "crazyflie_helix", "--controller", "cf-lee", "--rate", "500"], ["--rate", "cf-lee", "1000 Hz"]),
            (["--scenario", "crazyflie_helix", "--controller", "cf-xyz"], ["unknown controller 'cf-xyz'", "cf-oot-bb-fbsmc"]),
        ]:
            with self.subTest(args=args):
                r = run(*args)
                self.assertEqual(r.returncode, EXIT_USAGE, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                for w in words:
                    self.assertIn(w, r.stderr)

    def test_a_flight_does_not_depend_on_the_flights_before_it(self):
        # cf-pid and cf-indi share the firmware's PID statics, cf-brescianini has its own, cf-oot-* the slot's
        # static pair: 1 or 4 threads give the same rows, and each row is what bioquad_sim gives flying that
        # flight alone in a fresh process (bioquad_campaign --rerun)
        campaign = Path(SIM).with_name("bioquad_campaign")
        base = SOURCE / "examples" / "campaigns" / "crazyflie_gusty.toml"
        with tempfile.TemporaryDirectory() as tmp:
            spec = Path(tmp) / "c.toml"
            spec.write_text(f'schema_version = 1\nname = "threads"\nscenario = "{base}"\nflights = 4\nseed = 5\n'
                            'duration_s = 2\ncontrol_rate_hz = 1000\nintegrator = "rk4"\n'
                            'controllers = ["cf-pid", "cf-indi", "cf-brescianini", "cf-oot-bbi-lee", "cf-oot-bb-fbsmc", '
                            '"cf-mellinger"]\n'
                            '[[vary]]\nkey = "vehicle.mass_kg"\ndistribution = "uniform"\nmin = -0.2\nmax = 0.2\n'
                            'apply = "relative"\n')
            rows = []
            for threads in (1, 4):
                out = Path(tmp) / f"rows{threads}.csv"
                r = subprocess.run([str(campaign), str(spec), "--out", str(out), "--threads", str(threads), "--quiet"],
                                   capture_output=True, text=True, timeout=600)
                self.assertEqual(r.returncode, 0, r.stderr)
                lines = [l for l in out.read_text().splitlines() if not l.startswith("#")]
                rows.append([lines[0]] + sorted(lines[1:]))  # the header, then the rows by flight
            self.assertEqual(len(rows[0]), 1 + 4 * 6)
            self.assertEqual(rows[0][0], rows[1][0])
            header = rows[0][0].split(",")
            for one, four in zip(rows[0][1:], rows[1][1:]):
                self.assertEqual(one, four, one.split(",")[header.index("controller")])
            for line in rows[0][1:]:
                row = dict(zip(header, line.split(",")))
                if row["flight"] != "3" or row["controller"] not in ("cf-pid", "cf-indi", "cf-brescianini", "cf-oot-bbi-lee"):
                    continue
                cmd = subprocess.run([str(campaign), str(spec), "--rerun", "3", "--controller", row["controller"]],
                                     capture_output=True, text=True, check=True).stdout.split()
                self.assertEqual(cmd[0], "bioquad_sim")
                alone = subprocess.run([SIM] + cmd[1:] + ["--quiet", "--summary", "-"], capture_output=True, text=True)
                m = json.loads(alone.stdout)["metrics"]
                self.assertEqual(float(row["rms_position_error_m"]), m["rms_position_error_m"], row["controller"])

    def test_it_says_it_links_gpl_code(self):
        for flag in ("--version", "--help"):
            self.assertIn("GPL-3.0", run(flag).stdout)


class WithoutTheFirmware(unittest.TestCase):
    def test_a_crazyflie_name_says_how_to_build_the_firmware_in(self):
        r = run("--scenario", "crazyflie_helix", "--controller", "cf-mellinger")
        self.assertEqual(r.returncode, EXIT_USAGE)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        for w in ("cf-mellinger", "FETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE", "BIOQUAD_CRAZYFLIE=ON"):
            self.assertIn(w, r.stderr)
        self.assertNotIn("GPL", run("--version").stdout)


if __name__ == "__main__":
    mode, SIM = sys.argv[1], sys.argv[2]
    suite = unittest.defaultTestLoader.loadTestsFromTestCase(WithTheFirmware if mode == "firmware" else WithoutTheFirmware)
    sys.exit(0 if unittest.TextTestRunner(verbosity=2).run(suite).wasSuccessful() else 1)
