#!/usr/bin/env python3
"""End-to-end test of scripts/plot.py on synthetic simulator CSVs.

Run: python3 tests/python/test_plot.py  (exits non-zero on failure)
"""
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

PLOT = Path(__file__).resolve().parents[2] / "scripts" / "plot.py"
FIGURES = ["trajectory.png", "commands.png", "thrust_torque.png",
           "disturbance.png", "attitude.png"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
COLUMNS = (
    "t x_d y_d z_d x y z vx vy vz phi theta psi p q r vx_c vy_c vz_c "
    "ax_c ay_c az_c phi_c theta_c psi_c p_c q_c r_c thrust tau_x tau_y tau_z "
    "w1 w2 w3 w4 dv_x dv_y dv_z E_px E_py E_pz E_vx E_vy E_vz E_sx E_sy E_sz "
    "S_x S_y S_z").split()


def write_csv(path, controller, error=0.3, drop=(), trailer=None, rows=500):
    """Write a helix-tracking run whose position error decays from `error` metres."""
    t = np.linspace(0.0, 20.0, rows)
    cols = {"t": t, "x_d": 2 * np.cos(0.5 * t), "y_d": 2 * np.sin(0.5 * t), "z_d": 0.2 * t}
    decay = error * np.exp(-t / 3)
    for axis in "xyz":
        cols[axis] = cols[f"{axis}_d"] + decay
    for i, name in enumerate(COLUMNS):  # everything else: distinct smooth signals
        cols.setdefault(name, np.sin((1 + i / 7) * t) * (1 + decay))
    if controller != "bb-bsmc":
        cols.update({n: np.full(rows, np.nan) for n in COLUMNS if n[:2] in ("E_", "S_")})
        cols["extra_unknown"] = np.full(rows, np.inf)  # must be ignored
    names = [n for n in reversed(cols) if n not in drop]  # order must not matter
    with open(path, "w") as f:
        f.write(f"# bioquad_version=0.1.0\n# scenario=disturbed\n# controller={controller}\n"
                "# control_rate_hz=10000\n# log_rate_hz=100\n# rtol=1e-8\n")
        f.write(",".join(names) + "\n")
        np.savetxt(f, np.column_stack([cols[n] for n in names]), delimiter=",", fmt="%.9g")
        if trailer:
            f.write(trailer + "\n")
    return path


class PlotTest(unittest.TestCase):
    def setUp(self):
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        self.tmp = Path(tmp.name)
        self.out = self.tmp / "figs"

    def run_plot(self, *csvs, extra=()):
        return subprocess.run([sys.executable, str(PLOT), *map(str, csvs), "--out", str(self.out), *extra],
                              capture_output=True, text=True, timeout=300)

    def test_only_and_prefix_select_and_name_the_figures(self):
        csv = write_csv(self.tmp / "bsmc.csv", "bb-bsmc")
        result = self.run_plot(csv, extra=("--only", "trajectory,disturbance", "--prefix", "fig7_"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(p.name for p in self.out.iterdir()), ["fig7_disturbance.png", "fig7_trajectory.png"])
        bad = self.run_plot(csv, extra=("--only", "trajectory,fig99"))
        self.assertEqual(bad.returncode, 2)
        self.assertIn("fig99", bad.stderr)

    def test_overlaid_runs_write_every_figure(self):
        csvs = [write_csv(self.tmp / "bsmc.csv", "bb-bsmc"),
                write_csv(self.tmp / "pid.csv", "pid", error=0.6, trailer="# end=fault t=19.9")]
        result = self.run_plot(*csvs)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(len(result.stdout.splitlines()), len(FIGURES), result.stdout)
        for name in FIGURES:
            png = self.out / name
            self.assertTrue(png.is_file(), name)
            self.assertEqual(png.read_bytes()[:8], PNG_MAGIC, name)
            self.assertGreater(png.stat().st_size, 20_000, name)

    def test_bad_input_exits_2_with_one_line_and_no_figure(self):
        good = write_csv(self.tmp / "good.csv", "bb-bsmc")
        meta_only = self.tmp / "meta_only.csv"
        meta_only.write_text("# controller=pid\n# end=complete\n")
        header_only = self.tmp / "header_only.csv"
        header_only.write_text("# controller=pid\n" + ",".join(COLUMNS) + "\n# end=fault\n")
        cases = {
            "no such file": [good, self.tmp / "missing.csv"],
            "thrust": [write_csv(self.tmp / "no_thrust.csv", "pid", drop={"thrust"})],
            "no header row": [meta_only],
            "no data rows": [header_only],
        }
        for needle, csvs in cases.items():
            with self.subTest(needle):
                result = self.run_plot(*csvs)
                self.assertEqual(result.returncode, 2, result.stderr)
                self.assertEqual(len(result.stderr.strip().splitlines()), 1, result.stderr)
                self.assertIn(needle, result.stderr.lower())
                self.assertNotIn("Traceback", result.stderr)
                self.assertFalse(self.out.exists() and any(self.out.iterdir()))


if __name__ == "__main__":
    unittest.main()
