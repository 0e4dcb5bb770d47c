#!/usr/bin/env python3
"""bioquad_campaign through its command line (docs/campaign.md): bad input (exit 2, one line, nothing
created or touched), the same rows for any --threads and --shard (byte for byte after merge), merge's
refusals, --resume after SIGKILL with no flight lost or duplicated, the Slurm array and GNU parallel
recipes, re-running a flight alone with bioquad_sim, trajectories of failed flights, progress lines.

usage: test_campaign_cli.py BIOQUAD_CAMPAIGN BIOQUAD_SIM SOURCE_DIR"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

from campaign_cli_support import CampaignCliCase, run

# Under the asan preset (BIOQUAD_SANITIZED=1) the programs are sanitized: ASan reserves terabytes of address
# space, so an address-space limit cannot apply, and UBSan's checks need descriptors of their own.
SANITIZED = os.environ.get("BIOQUAD_SANITIZED") == "1"
# Flights of the campaigns a signal stops midway: enough that the signal comes long before the end. The
# sanitized programs fly about ten times slower, so a quarter of them is still as long a run.
INTERRUPTED_FLIGHTS = 100 if SANITIZED else 400

CAMPAIGN, SIM, SOURCE = sys.argv[1], sys.argv[2], Path(sys.argv[3])
del sys.argv[1:4]

SPEC = """schema_version = 1
name = "cli"
scenario = "disturbed"
flights = {flights}
seed = {seed}
duration_s = {duration}
control_rate_hz = 500
controllers = ["bb-fbsmc", "cb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.2
max = 0.2
apply = "relative"
[[vary]]
key = "noise.position_m"
distribution = "fixed"
value = 0.001
[[vary]]
key = "motor.time_constant_s"
distribution = "log_uniform"
min = 0.01
max = 0.04
[pass]
max_position_error_m = {{ max = {max_error} }}
"""


def data_rows(path):
    return sorted(l for l in Path(path).read_text().splitlines() if l and not l.startswith("#"))[:-1] \
        if False else [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]


class CampaignCli(CampaignCliCase):
    CAMPAIGN = CAMPAIGN

    def setUp(self):
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        self.dir = Path(tmp.name)

    def spec(self, name="c.toml", flights=12, seed=5, duration=0.5, max_error=9.0):
        p = self.dir / name
        p.write_text(SPEC.format(flights=flights, seed=seed, duration=duration, max_error=max_error))
        return p

    def campaign(self, *args, ok=True):
        r = run(CAMPAIGN, *args)
        if ok:
            self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def test_bad_input_exits_2_with_one_line_and_touches_nothing(self):
        spec = self.spec()
        existing = self.dir / "existing.csv"
        existing.write_text("precious\n")
        bad_spec = self.dir / "bad.toml"
        bad_spec.write_text(SPEC.format(flights=3, seed=1, duration=0.5, max_error=1).replace(
            'key = "vehicle.mass_kg"', 'key = "vehicle.mass"'))
        out = self.dir / "new.csv"
        cases = [
            ([self.dir / "none.toml", "--out", out], ["cannot read campaign", "none.toml"]),
            ([bad_spec, "--out", out], ["bad.toml:10:7: vary[0].key:", "not a numeric scenario key"]),
            ([spec, "--out", out, "--shard", "0/3"], ["--shard", "'0/3'"]),
            ([spec, "--out", out, "--shard", "4/3"], ["--shard", "1 <= K <= M"]),
            ([spec, "--out", out, "--shard", "a/b"], ["--shard"]),
            ([spec, "--out", out, "--shard", "3"], ["--shard"]),
            ([spec, "--out", out, "--shard", "1/0"], ["--shard"]),
            ([spec, "--out", out, "--shard", "1/3x"], ["--shard"]),
            ([spec, "--out", existing], ["exists", "--resume"]),
            ([spec, "--out", out, "--threads", "0"], ["--threads"]),
            ([spec, "--out", self.dir / "missing" / "x.csv"], ["cannot create", "No such file"]),
            ([spec, "--rerun", "12", "--controller", "bb-fbsmc"], ["--rerun", "[0, 12)"]),
            ([spec, "--rerun", "1", "--controller", "bb-sat"], ["--controller", "bb-sat"]),
            ([spec], ["--out is required"]),
            ([spec, "--out", spec, "--resume"], ["--out", "names the campaign file", "which is read"]),
            ([spec, "--out", "-"], ["--out", "standard output"]),
            ([spec, "--out", out, "--rerun", "1"], ["--rerun cannot be combined with --out"]),
            ([spec, "--out", out, "--shard", "1/2\nX"], ["--shard", "1/2\\nX"]),
            (["merge", "--out", existing, spec], ["not a bioquad_campaign rows file"]),
            ([spec, "--out", out, "--trajectories", "some"], ["--trajectories"]),
            # a trajectory directory that cannot be made was exit 3 after the rows file had been created
            ([spec, "--out", out, "--trajectories", "failed", "--trajectory-dir", self.dir / "missing" / "t"],
             ["--trajectory-dir: cannot create", "No such file"]),
            ([spec, "--out", out, "--shard", "9223372036854775808/9223372036854775808"], ["--shard"]),
        ]
        for args, words in cases:
            with self.subTest(args=args):
                self.bad(args, words)
                self.assertFalse(out.exists())
        self.assertEqual(existing.read_text(), "precious\n")
        # a refused --out leaves no trajectory directory behind
        self.bad([spec, "--out", existing, "--trajectories", "all", "--trajectory-dir", self.dir / "made"], ["exists"])
        self.assertFalse((self.dir / "made").exists())
        self.assertFalse(out.exists())

    def test_more_shards_than_flights_lose_no_flight(self):
        spec = self.spec(flights=3)
        big = 2**63 - 1
        for k, flight in ((big, 2), (-(-2 * big // 3), 1), (-(-2 * big // 3) - 1, None), (1, None)):  # ceil(2 M / 3)
            out = self.dir / f"s{k}.csv"
            self.campaign(spec, "--shard", f"{k}/{big}", "--out", out, "--quiet")
            self.assertEqual(sorted({r.split(",")[0] for r in data_rows(out)[1:]}),
                             [] if flight is None else [str(flight)], k)

    def test_the_committed_campaign_flies_every_controller(self):
        listed = run(SIM, "--list").stdout.split("controllers:")[1].split()
        text = (SOURCE / "examples" / "campaigns" / "robustness.toml").read_text()
        self.assertGreater(len(listed), 8)
        self.campaign(SOURCE / "examples" / "campaigns" / "robustness.toml", "--rerun", "0", "--controller", "px4")
        for name in listed:
            self.assertIn(f'"{name}"', text, f"{name} (bioquad_sim --list) is not in the robustness campaign")

    def test_progress_bar_on_a_terminal(self):
        import pty
        spec = self.spec(flights=4)
        master, slave = pty.openpty()
        p = subprocess.Popen([CAMPAIGN, spec, "--out", self.dir / "rows.csv"], stderr=slave, stdout=subprocess.DEVNULL)
        os.close(slave)
        text = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            text += chunk
        self.assertEqual(p.wait(), 0)
        os.close(master)
        self.assertIn(b"\r[##############################] 100.0 % 8/8 rows", text)
        self.assertIn(b"M drone-steps/s, ETA", text)

    def test_bioquad_sim_set_refuses_bad_keys_and_values(self):
        cases = [("vehicle.mass=1", "--set: vehicle.mass: not a numeric"),
                 ("vehicle.mass_kg=abc", "is not KEY=NUMBER"),
                 ("vehicle.mass_kg=nan", "is not KEY=NUMBER"),
                 ("vehicle.inertia_kgm2=1", "a vector of 3 elements"),
                 ("vehicle.mass_kg=-1", "--set vehicle.mass_kg: must be"),
                 ("noise.position_m[5]=1", "not a numeric"),
                 ("=3", "is not KEY=NUMBER")]
        for arg, words in cases:
            with self.subTest(arg=arg):
                r = run(SIM, "--scenario", "disturbed", "--duration", "0.01", "--set", arg, "--quiet")
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn(words, r.stderr)
        summary = json.loads(run(SIM, "--scenario", "disturbed", "--duration", "0.5", "--set", "vehicle.mass_kg=0.3",
                                 "--quiet", "--summary", "-").stdout)
        nominal = json.loads(run(SIM, "--scenario", "disturbed", "--duration", "0.5", "--quiet", "--summary", "-").stdout)
        self.assertNotEqual(summary["metrics"], nominal["metrics"])  # the heavier plant flies differently

    def test_help_documents_the_exit_statuses(self):
        for args in (["--help"], ["merge", "--help"]):
            r = self.campaign(*args)
            self.assertIn("Exit status: 0 done", r.stdout)
            self.assertIn("2 bad input", r.stdout)
            self.assertIn("130 interrupted", r.stdout)

    def test_merge_never_replaces_a_file(self):
        spec = self.spec()
        self.campaign(spec, "--out", self.dir / "one.csv", "--quiet")
        existing = self.dir / "existing.csv"
        existing.write_text("precious\n")
        self.bad(["merge", "--out", existing, self.dir / "one.csv"], ["exists"])
        self.assertEqual(existing.read_text(), "precious\n")
        r = self.campaign("merge", "--out", "-", self.dir / "one.csv")
        self.assertEqual(len([l for l in r.stdout.splitlines() if not l.startswith("#")]), 1 + 12 * 2)

    def test_same_rows_for_any_threads_and_shards(self):
        spec = self.spec()
        self.campaign(spec, "--threads", "1", "--out", self.dir / "one.csv", "--quiet")
        self.campaign(spec, "--threads", "2", "--out", self.dir / "two.csv", "--quiet")
        shards = []
        for k in (1, 2, 3):
            shards.append(self.dir / f"s{k}.csv")
            self.campaign(spec, "--threads", "2", "--shard", f"{k}/3", "--out", shards[-1], "--quiet")
        self.assertEqual(sorted(data_rows(self.dir / "one.csv")[1:]), sorted(data_rows(self.dir / "two.csv")[1:]))
        for name, files in (("m1", [self.dir / "one.csv"]), ("m2", [self.dir / "two.csv"]), ("m3", shards[::-1])):
            self.campaign("merge", "--out", self.dir / f"{name}.csv", *files)
        m1 = (self.dir / "m1.csv").read_bytes()
        self.assertEqual((self.dir / "m2.csv").read_bytes(), m1)
        self.assertEqual((self.dir / "m3.csv").read_bytes(), m1)
        rows = data_rows(self.dir / "m1.csv")
        self.assertEqual(len(rows), 1 + 12 * 2)
        header = rows[0].split(",")
        for col in ("flight", "controller", "vehicle.mass_kg", "noise.position_m[0]", "motor.time_constant_s",
                    "noise_seed", "status", "pass", "fault_cause", "rms_position_error_after_transient_m", "reason"):
            self.assertIn(col, header)

    def test_merge_refuses_missing_duplicated_and_foreign_shards(self):
        spec = self.spec()
        for k in (1, 2):
            self.campaign(spec, "--shard", f"{k}/2", "--out", self.dir / f"s{k}.csv", "--quiet")
        other = self.spec("other.toml", seed=6)
        self.campaign(other, "--shard", "2/2", "--out", self.dir / "o2.csv", "--quiet")
        out = self.dir / "merged.csv"
        self.bad(["merge", "--out", out, self.dir / "s1.csv"], ["missing", "rows missing in all"])
        self.bad(["merge", "--out", out, self.dir / "s1.csv", self.dir / "s1.csv", self.dir / "s2.csv"],
                 ["more than one row"])
        self.bad(["merge", "--out", out, self.dir / "s1.csv", self.dir / "o2.csv"], ["another campaign"])
        self.assertFalse(out.exists())
        self.campaign("merge", "--out", out, self.dir / "s2.csv", self.dir / "s1.csv")

    def test_a_damaged_row_inside_a_rows_file_is_refused(self):
        # A row damaged inside the file (not a row cut at its end by a kill) was kept by --resume and merge.
        spec = self.spec(flights=3)
        good = self.dir / "good.csv"
        self.campaign(spec, "--out", good, "--quiet")
        lines = good.read_text().split("\n")
        header_at = next(i for i, l in enumerate(lines) if l.startswith("flight,"))
        damaged = {"a field lost": lambda l: l.replace(",", "", 1),
                   "a field too many": lambda l: l.replace(",", ",,", 1),
                   "an unclosed reason": lambda l: l[:-1],
                   "a lone quote in the reason": lambda l: l[:-1] + '"x"'}
        for how, damage in damaged.items():
            with self.subTest(how=how):
                bad = self.dir / "bad.csv"
                row = header_at + 2
                bad.write_text("\n".join(lines[:row] + [damage(lines[row])] + lines[row + 1:]))
                before = bad.read_bytes()
                line = f"line {row + 1} is not a whole row"
                self.bad(["merge", "--out", self.dir / "m.csv", bad], [line])
                self.bad([spec, "--out", bad, "--resume", "--quiet"], [line, "damaged"])
                self.assertEqual(bad.read_bytes(), before)
        bad.write_text("\n".join(lines[:header_at] + [lines[header_at].replace("noise_seed", "noise_sed")] +
                                 lines[header_at + 1:]))
        self.bad([spec, "--out", bad, "--resume", "--quiet"], ["its column line is not this campaign's"])
        self.assertFalse((self.dir / "m.csv").exists())

    def test_resume_after_sigkill_loses_and_duplicates_nothing(self):
        spec = self.spec(flights=INTERRUPTED_FLIGHTS, duration=1.0)
        out = self.dir / "killed.csv"
        p = subprocess.Popen([CAMPAIGN, spec, "--threads", "2", "--out", out, "--quiet"])
        deadline = time.time() + 60
        while time.time() < deadline and (not out.exists() or len(data_rows(out)) < 20):
            time.sleep(0.02)
        p.send_signal(signal.SIGKILL)
        p.wait()
        kept = len(data_rows(out)) - 1
        self.assertGreater(kept, 0)
        self.assertLess(kept, 2 * INTERRUPTED_FLIGHTS, "the campaign finished before the kill: make it longer")
        self.bad(["merge", "--out", self.dir / "early.csv", out], ["missing"])
        self.campaign(spec, "--threads", "2", "--out", out, "--resume", "--quiet")
        self.campaign("merge", "--out", self.dir / "resumed.csv", out)
        self.campaign(spec, "--threads", "2", "--out", self.dir / "clean.csv", "--quiet")
        self.campaign("merge", "--out", self.dir / "reference.csv", self.dir / "clean.csv")
        self.assertEqual((self.dir / "resumed.csv").read_bytes(), (self.dir / "reference.csv").read_bytes())
        # a resume of another campaign's file is refused
        self.bad([self.spec("x.toml", seed=9, flights=INTERRUPTED_FLIGHTS, duration=1.0), "--out", out, "--resume"],
                 ["another campaign"])

    def test_a_second_process_on_the_same_rows_file_is_refused(self):
        # A --resume while the first process still writes the file (a requeued Slurm task, the same command
        # in two terminals) appended the same flights again; it is refused until that process has ended.
        spec = self.spec(flights=4000, duration=1.0)  # about 8 s of flights: both runs are stopped early
        out = self.dir / "rows.csv"

        def start_and_wait(*extra):
            before = len(data_rows(out)) if out.exists() else 0
            p = subprocess.Popen([CAMPAIGN, spec, "--threads", "1", "--out", out, "--quiet", *extra])
            deadline = time.time() + 60
            while time.time() < deadline and (not out.exists() or len(data_rows(out)) < before + 5):
                time.sleep(0.02)
            return p
        first = start_and_wait()
        self.bad([spec, "--threads", "1", "--out", out, "--resume", "--quiet"], ["is being written by another"])
        first.send_signal(signal.SIGKILL)
        first.wait()
        second = start_and_wait("--resume")  # the lock died with the first process
        second.send_signal(signal.SIGTERM)
        self.assertEqual(second.wait(timeout=60), 130)
        keys = [tuple(r.split(",")[:2]) for r in data_rows(out)[1:]]
        self.assertEqual(len(keys), len(set(keys)), "a flight is in the rows file twice")
        self.assertLess(len(keys), 8000, "the campaign finished before the kill: make it longer")

    def test_signals_keep_whole_rows_and_remove_temporaries(self):
        """SIGTERM stops cleanly (exit 130); SIGHUP ends at once with its status and removes the temporary
        trajectory files; a file-size limit (SIGXFSZ) cuts a row. Each time the rows file holds only whole
        rows of this campaign (a cut one is dropped by --resume), and --resume finishes it exactly."""
        import resource
        spec = self.spec(flights=INTERRUPTED_FLIGHTS, duration=1.0)
        self.campaign(spec, "--threads", "2", "--out", self.dir / "clean.csv", "--quiet")
        self.campaign("merge", "--out", self.dir / "reference.csv", self.dir / "clean.csv")
        reference = (self.dir / "reference.csv").read_bytes()

        def limit_size():
            resource.setrlimit(resource.RLIMIT_FSIZE, (3000, 3000))

        cases = [(signal.SIGTERM, 130, None), (signal.SIGHUP, -signal.SIGHUP, None),
                 (None, -signal.SIGXFSZ, limit_size)]
        for sig, status, pre in cases:
            with self.subTest(sig=sig, status=status):
                out = self.dir / f"rows{status}.csv"
                traj = self.dir / f"traj{status}"
                # the size limit is for the rows file: no trajectories then (they are larger than the limit)
                p = subprocess.Popen([CAMPAIGN, spec, "--threads", "2", "--out", out, "--quiet", "--trajectories",
                                      "none" if pre else "all", "--trajectory-dir", traj], preexec_fn=pre,
                                     stderr=subprocess.PIPE, text=True)
                if sig is not None:
                    deadline = time.time() + 60
                    while time.time() < deadline and (not out.exists() or len(data_rows(out)) < 10):
                        time.sleep(0.02)
                    p.send_signal(sig)
                _, err = p.communicate(timeout=120)
                self.assertEqual(p.returncode, status, err)
                self.assertLessEqual(len(err.strip().splitlines()), 1, err)
                traj.mkdir(exist_ok=True)
                self.assertEqual([f for f in os.listdir(traj) if f.endswith(".tmp")], [])
                for f in os.listdir(traj):  # every trajectory left is complete
                    self.assertIn("# end=", (traj / f).read_text()[-200:], f)
                kept = len(data_rows(out)) - 1
                self.assertGreater(kept, 0)
                self.assertLess(kept, 2 * INTERRUPTED_FLIGHTS)
                self.campaign(spec, "--threads", "2", "--out", out, "--resume", "--quiet")
                merged = self.dir / f"merged{status}.csv"
                self.campaign("merge", "--out", merged, out)
                self.assertEqual(merged.read_bytes(), reference)

    def test_sigint_and_sigterm_during_merge_remove_its_temporary(self):
        # merge and --rerun --scenario-out have no flights to finish: SIGINT and SIGTERM end them at once (the
        # signal's status) after removing the temporary file, as any other signal does; they left it behind.
        spec = self.spec(flights=1)
        self.campaign(spec, "--out", self.dir / "one.csv", "--quiet")
        meta, rows = [], []
        for line in (self.dir / "one.csv").read_text().splitlines():
            (meta if line.startswith("#") else rows).append(line)
        n = 150000  # a rows file large enough that the merge is still writing when the signal comes
        rest = rows[1].split(",", 2)[2]
        with open(self.dir / "big.csv", "w") as f:
            f.write("\n".join(f"# flights={n}" if m.startswith("# flights=") else
                              "# controllers=bb-fbsmc" if m.startswith("# controllers=") else m for m in meta))
            f.write("\n" + rows[0] + "\n" + "".join(f"{i},bb-fbsmc,{rest}\n" for i in range(n)))
        for sig in (signal.SIGTERM, signal.SIGINT):
            with self.subTest(sig=sig):
                out_dir = self.dir / f"merge{int(sig)}"
                out_dir.mkdir()
                p = subprocess.Popen([CAMPAIGN, "merge", "--out", out_dir / "m.csv", self.dir / "big.csv"],
                                     stderr=subprocess.PIPE)
                deadline = time.time() + 60
                while time.time() < deadline and not os.listdir(out_dir) and p.poll() is None:
                    time.sleep(0.001)
                p.send_signal(sig)
                p.communicate(timeout=60)
                if p.returncode == 0:
                    self.skipTest("the merge finished before the signal")
                self.assertEqual(p.returncode, -sig)
                self.assertEqual(os.listdir(out_dir), [])

    def test_report_script(self):
        # scripts/campaign_report.py on rows whose metric is null everywhere (flights shorter than the
        # transient) or zero (time at the rotor limits): it drew log axes and died with a traceback.
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            self.skipTest("matplotlib not installed (scripts/requirements.txt)")
        report = [sys.executable, SOURCE / "scripts" / "campaign_report.py"]
        spec = self.spec(flights=4)
        rows = self.dir / "rows.csv"
        self.campaign(spec, "--out", rows, "--quiet")
        for metric in ("rms_position_error_after_transient_m", "time_at_rotor_limits_s"):
            with self.subTest(metric=metric):
                out = self.dir / metric
                r = run(*report, rows, "--out", out, "--metric", metric, "--param", "vehicle.mass_kg",
                        "--param", "noise.position_m", "--markdown", "-")
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(sorted(p.name for p in out.iterdir()),
                                 sorted(["pass_rate.png", f"{metric}_box.png", f"{metric}_cdf.png",
                                         f"{metric}_vs_vehicle_mass_kg.png", f"{metric}_vs_noise_position_m.png"]))
                self.assertIn("| `cb-fbsmc` | 4 | 100.0 % | 0 | 0 |", r.stdout)
        cut = self.dir / "cut.csv"
        cut.write_bytes(rows.read_bytes()[:-5])
        for args, words in (([rows, "--param", "controller"], ["--param controller: not a sampled column"]),
                            ([rows, "--metric", "status"], ["--metric status: not a summary metric"]),
                            ([cut], ["last row is cut short", "--resume"])):
            with self.subTest(args=args):
                r = run(*report, *args, "--out", self.dir / "bad")
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                for w in words:
                    self.assertIn(w, r.stderr)
                self.assertFalse((self.dir / "bad").exists())

    def test_trajectories_that_cannot_be_written_are_exit_3_and_counted(self):
        # They were one warning per flight and exit 0; the rows are still all flown and written.
        spec = self.spec(flights=4)
        traj = self.dir / "traj"
        for i in range(4):
            for c in ("bb-fbsmc", "cb-fbsmc"):
                (traj / f"flight{i}_{c}.csv").mkdir(parents=True)  # a directory where the file would go
        out = self.dir / "rows.csv"
        r = run(CAMPAIGN, spec, "--out", out, "--trajectories", "all", "--trajectory-dir", traj, "--quiet")
        self.assertEqual(r.returncode, 3, r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 2, r.stderr)
        self.assertIn("warning: cannot write", lines[0])
        self.assertIn("error: 8 trajectory files could not be written", lines[1])
        self.campaign("merge", "--out", self.dir / "merged.csv", out)
        self.assertEqual(len(data_rows(self.dir / "merged.csv")), 1 + 8)

    def test_every_output_path_is_checked_against_every_input_and_output_before_flying(self):
        # A trajectory that was the rows file replaced every row; one that was a link to the base scenario
        # replaced the scenario. Each is refused before anything is flown or written, by identity.
        base = self.dir / "base.toml"
        base.write_text(run(SIM, "--dump-scenario", "disturbed").stdout)
        spec = self.dir / "c.toml"
        spec.write_text(SPEC.format(flights=3, seed=5, duration=0.2, max_error=9.0).replace(
            'scenario = "disturbed"', 'scenario = "base.toml"'))
        traj = self.dir / "traj"
        traj.mkdir()
        cases = {
            "the rows file itself": (self.dir / "flight0_bb-fbsmc.csv", self.dir, None),
            "a link to the base scenario": (self.dir / "rows.csv", traj, ("flight1_cb-fbsmc.csv", base)),
            "a link to the campaign file": (self.dir / "rows.csv", traj, ("flight2_bb-fbsmc.csv", spec)),
            "a hard link to the rows file": (self.dir / "rows.csv", traj, ("flight0_cb-fbsmc.csv", "hard")),
            "two trajectories, one file": (self.dir / "rows.csv", traj, ("flight0_bb-fbsmc.csv", traj / "flight1_bb-fbsmc.csv")),
        }
        for how, (out, where, link) in cases.items():
            with self.subTest(how=how):
                for p in list(traj.iterdir()):
                    p.unlink()
                if out.exists():
                    out.unlink()
                before = {p: p.read_bytes() for p in (base, spec)}
                args = [spec, "--out", out, "--trajectories", "all", "--trajectory-dir", where, "--quiet"]
                if link is not None and link[1] == "hard":
                    self.campaign(spec, "--out", out, "--quiet", "--shard", "1/3")
                    os.link(out, traj / link[0])
                    args += ["--resume", "--shard", "1/3"]
                elif link is not None:
                    (traj / "flight1_bb-fbsmc.csv").write_text("precious\n")
                    os.symlink(link[1], traj / link[0])
                rows_before = out.read_bytes() if out.exists() else None
                r = run(CAMPAIGN, *args)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn("name", r.stderr)
                self.assertEqual({p: p.read_bytes() for p in (base, spec)}, before)
                self.assertEqual(out.read_bytes() if out.exists() else None, rows_before)
                self.assertEqual([p.name for p in traj.iterdir() if p.name.endswith(".tmp")], [])

    def test_resume_and_merge_refuse_the_same_rows(self):
        # A row of a flight outside the file's range was refused by merge and kept by --resume.
        spec = self.spec(flights=6, duration=0.2)
        one, two = self.dir / "s1.csv", self.dir / "s2.csv"
        self.campaign(spec, "--out", one, "--shard", "1/2", "--quiet")
        self.campaign(spec, "--out", two, "--shard", "2/2", "--quiet")
        foreign = data_rows(two)[1]  # flight 3: shard 2's
        for how, row in {"a flight of another shard": foreign,
                         "a flight past the campaign": "99" + foreign[foreign.index(","):],
                         "a negative flight": "-1" + foreign[foreign.index(","):],
                         "an unknown controller": foreign.replace("bb-fbsmc", "bb-xyz").replace("cb-fbsmc", "bb-xyz")}.items():
            with self.subTest(how=how):
                bad = self.dir / "bad.csv"
                bad.write_text(one.read_text() + row + "\n")
                before = bad.read_bytes()
                self.bad([spec, "--out", bad, "--shard", "1/2", "--resume", "--quiet"], ["not of this campaign"])
                self.assertEqual(bad.read_bytes(), before)
                if how != "a flight of another shard":  # merge takes any flight of the campaign
                    self.bad(["merge", "--out", self.dir / "m.csv", bad, two], ["not of this campaign"])
        # a duplicated row: the same words from both
        bad = self.dir / "dup.csv"
        bad.write_text(one.read_text() + data_rows(one)[1] + "\n")
        self.bad([spec, "--out", bad, "--shard", "1/2", "--resume", "--quiet"], ["more than one row"])
        self.bad(["merge", "--out", self.dir / "m.csv", bad, two], ["more than one row"])
        self.assertFalse((self.dir / "m.csv").exists())

    @unittest.skipIf(SANITIZED, "an address-space limit cannot apply to an ASan-instrumented program")
    def test_threads_that_cannot_start_reduce_the_pool(self):
        # GIVEN --threads 1024 under a 1 GiB address-space limit (8 MiB per thread stack: most cannot
        # start) THEN a warning and the campaign flies every row, as with one thread (it aborted)
        import resource
        spec = self.spec(flights=4, duration=0.2)
        one, many = self.dir / "one.csv", self.dir / "many.csv"
        self.campaign(spec, "--out", one, "--threads", "1", "--quiet")
        limit = lambda: resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        r = run(CAMPAIGN, spec, "--out", many, "--threads", "1024", "--quiet", preexec_fn=limit)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("warning: only ", r.stderr)
        self.assertIn("worker threads could start", r.stderr)
        self.assertEqual(sorted(data_rows(many)), sorted(data_rows(one)))

    def test_a_small_stack_and_few_descriptors(self):
        # GIVEN a 64 KiB stack (the default size of every worker thread's stack: a flight crashed with
        # SIGSEGV) THEN the rows of the default stack, trajectories included
        import resource
        spec = self.spec(flights=4, duration=0.2)
        one, small = self.dir / "one.csv", self.dir / "small.csv"
        self.campaign(spec, "--out", one, "--threads", "1", "--quiet")
        stack = lambda: resource.setrlimit(resource.RLIMIT_STACK, (64 * 1024, 64 * 1024))
        r = run(CAMPAIGN, spec, "--out", small, "--threads", "3", "--trajectories", "all", "--quiet", preexec_fn=stack)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(data_rows(small)), sorted(data_rows(one)))
        self.assertEqual(len(list((self.dir / "small.csv.trajectories").iterdir())), 8)
        # GIVEN 8 descriptors and 3 threads writing trajectories THEN each that cannot be opened is a
        # counted trajectory error (exit 3), every row is written, no temporary is left
        if SANITIZED:
            return  # the sanitizers' own descriptors
        few = self.dir / "few.csv"
        fds = lambda: resource.setrlimit(resource.RLIMIT_NOFILE, (8, 8))
        r = run(CAMPAIGN, spec, "--out", few, "--threads", "3", "--trajectories", "all", "--quiet", preexec_fn=fds)
        self.assertIn(r.returncode, (0, 3), r.stderr)
        self.assertEqual(sorted(data_rows(few)), sorted(data_rows(one)))
        self.assertEqual([p for p in (self.dir / "few.csv.trajectories").iterdir() if p.name.endswith(".tmp")], [])

    def test_an_inherited_ignored_sigint_and_a_closed_stderr_pipe(self):
        # GIVEN SIGINT ignored by the parent THEN it does not interrupt the campaign (it stopped with 130)
        spec = self.spec(flights=40, duration=0.5)
        out = self.dir / "rows.csv"
        proc = subprocess.Popen([CAMPAIGN, spec, "--out", out, "--threads", "2", "--quiet"], stderr=subprocess.PIPE,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
        self.assertEqual(proc.returncode, 0, err)
        self.assertEqual(len(data_rows(out)), 1 + 80)
        # GIVEN stderr a pipe with no reader THEN the progress and the last line raise no SIGPIPE
        out2 = self.dir / "rows2.csv"
        read, write = os.pipe()
        os.close(read)
        r = subprocess.run([CAMPAIGN, spec, "--out", out2, "--shard", "1/10"], stderr=write, timeout=300)
        os.close(write)
        self.assertEqual(r.returncode, 0)
        self.assertEqual(len(data_rows(out2)), 1 + 8)

    def test_a_failed_write_of_standard_output_is_exit_3(self):
        spec = self.spec()
        self.campaign(spec, "--out", self.dir / "one.csv", "--quiet")
        with open("/dev/full", "w") as full:
            for args in (["merge", "--out", "-", self.dir / "one.csv"], ["--help"],
                         [spec, "--rerun", "1", "--controller", "bb-fbsmc"]):
                r = subprocess.run([CAMPAIGN, *map(str, args)], stdout=full, stderr=subprocess.PIPE, text=True)
                self.assertEqual(r.returncode, 3, (args, r.stderr))
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn("No space left on device", r.stderr)

    def test_campaign_script_keeps_an_earlier_rows_file(self):
        # scripts/campaign.sh deleted an earlier rows file unless RESUME=1: one forgotten variable lost an
        # interrupted run of many minutes. It refuses before building or flying anything.
        out = self.dir / "campaign"
        out.mkdir()
        (out / "robustness.csv").write_text("precious\n")
        env = {k: v for k, v in os.environ.items() if k not in ("RESUME", "FRESH")}
        env.update(OUT_DIR=str(out), BUILD_DIR=str(self.dir / "no-build"), SHARD="1/500")
        r = run("bash", SOURCE / "scripts" / "campaign.sh", env=env)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("RESUME=1 finishes it, FRESH=1 deletes it", r.stderr)
        self.assertEqual((out / "robustness.csv").read_text(), "precious\n")
        self.assertEqual(sorted(os.listdir(out)), ["robustness.csv"])
        self.assertFalse((self.dir / "no-build").exists())

    def test_slurm_array_recipe(self):
        spec = self.spec()
        script = SOURCE / "scripts" / "campaign_slurm.sh"
        def task(k, count, **extra):
            env = {key: value for key, value in os.environ.items() if key != "SHARDS"}
            env.update(SLURM_ARRAY_TASK_ID=str(k), SLURM_ARRAY_TASK_COUNT=str(count), SLURM_CPUS_PER_TASK="1",
                       BIOQUAD_CAMPAIGN=CAMPAIGN, **extra)
            return run("bash", script, spec, self.dir / "slurm", env=env)
        for k in (1, 2, 4):
            r = task(k, 4)
            self.assertEqual(r.returncode, 0, r.stderr)
        # shard 3 flown again alone (sbatch --array=3: SLURM_ARRAY_TASK_COUNT is 1), which needs SHARDS;
        # without it the task was --shard 3/1
        for k, count in ((3, 1), (0, 4)):
            r = task(k, count)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(f"array task {k} is not a shard of {count}", r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertFalse((self.dir / "slurm" / "shard3.csv").exists())
        r = task(3, 1, SHARDS="4")
        self.assertEqual(r.returncode, 0, r.stderr)
        shards = sorted((self.dir / "slurm").glob("shard*.csv"))
        self.assertEqual(len(shards), 4)
        self.campaign("merge", "--out", self.dir / "slurm.csv", *shards)
        self.campaign(spec, "--out", self.dir / "one.csv", "--quiet")
        self.campaign("merge", "--out", self.dir / "ref.csv", self.dir / "one.csv")
        self.assertEqual((self.dir / "slurm.csv").read_bytes(), (self.dir / "ref.csv").read_bytes())

    @unittest.skipUnless(shutil.which("parallel"), "GNU parallel not installed (scripts/setup.sh installs it)")
    def test_gnu_parallel_recipe(self):
        spec = self.spec()
        r = run("parallel", "--will-cite", "-j", "2", CAMPAIGN, spec, "--threads", "1", "--shard", "{}/3",
                "--out", self.dir / "p{}.csv", "--resume", "--quiet", ":::", "1", "2", "3")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.campaign("merge", "--out", self.dir / "par.csv", *[self.dir / f"p{k}.csv" for k in (1, 2, 3)])
        self.campaign(spec, "--out", self.dir / "one.csv", "--quiet")
        self.campaign("merge", "--out", self.dir / "ref.csv", self.dir / "one.csv")
        self.assertEqual((self.dir / "par.csv").read_bytes(), (self.dir / "ref.csv").read_bytes())

    def test_rerun_command_reproduces_the_row(self):
        spec = self.spec(flights=3)
        self.campaign(spec, "--out", self.dir / "rows.csv", "--quiet")
        rows = data_rows(self.dir / "rows.csv")
        header = rows[0].split(",")
        row = next(dict(zip(header, r.split(","))) for r in rows[1:] if r.startswith("2,cb-fbsmc,"))
        cmd = self.campaign(spec, "--rerun", "2", "--controller", "cb-fbsmc").stdout.strip()
        self.assertTrue(cmd.startswith("bioquad_sim "), cmd)
        summary = self.dir / "s.json"
        r = subprocess.run(cmd.replace("bioquad_sim", SIM, 1) + f" --quiet --summary {summary}", shell=True,
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        metrics = json.loads(summary.read_text())["metrics"]
        for key in ("rms_position_error_m", "max_position_error_m", "torque_effort_N2m2s", "mean_rotor_power_W"):
            self.assertEqual(float(row[key]), metrics[key], key)  # exactly: same flight, same numbers
        # --scenario-out writes the flight's complete scenario file: bioquad_sim flies it to the same numbers
        scenario = self.dir / "flight2.toml"
        self.campaign(spec, "--rerun", "2", "--controller", "cb-fbsmc", "--scenario-out", scenario)
        summary2 = self.dir / "s2.json"
        r = run(SIM, "--scenario", scenario, "--quiet", "--summary", summary2)
        self.assertEqual(r.returncode, 0, r.stderr)
        metrics2 = json.loads(summary2.read_text())["metrics"]
        for key in ("rms_position_error_m", "max_position_error_m", "torque_effort_N2m2s", "mean_rotor_power_W"):
            self.assertEqual(float(row[key]), metrics2[key], key)
        self.bad([spec, "--scenario-out", self.dir / "x.toml"], ["--scenario-out needs --rerun"])
        self.bad([spec, "--rerun", "1", "--controller", "bb-fbsmc", "--scenario-out", spec], ["--scenario-out", "campaign file"])

    def test_every_flight_reruns_alone_by_command_and_by_scenario_file(self):
        # Noise seeds are the top 63 bits of a 64-bit draw, so a scenario file (TOML integers are signed
        # 64-bit) holds every one: flights whose seed is >= 2^62 would have had one >= 2^63 from all 64 bits.
        spec = self.spec(flights=12)
        self.campaign(spec, "--out", self.dir / "rows.csv", "--quiet")
        rows = data_rows(self.dir / "rows.csv")
        header = rows[0].split(",")
        table = [dict(zip(header, r.split(","))) for r in rows[1:] if ",bb-fbsmc," in r]
        for row in table:
            self.assertLess(int(row["noise_seed"]), 2**63, row["flight"])
        high = [r for r in table if int(r["noise_seed"]) >= 2**62][:3]
        low = [r for r in table if int(r["noise_seed"]) < 2**62][:2]
        self.assertGreater(len(high), 0)
        self.assertGreater(len(low), 0)
        metric_keys = header[header.index("samples") + 1:header.index("reason")]
        for row in high + low:
            flight = row["flight"]
            scenario = self.dir / f"flight{flight}.toml"
            cmd = self.campaign(spec, "--rerun", flight, "--controller", "bb-fbsmc", "--scenario-out", scenario)
            self.assertIn("--seed " + row["noise_seed"] + "\n", cmd.stdout)
            self.assertIn("\nseed = " + row["noise_seed"] + "  #", scenario.read_text())
            flown = {}
            flown["file"] = run(SIM, "--scenario", scenario, "--quiet", "--summary", "-")
            flown["command"] = subprocess.run(cmd.stdout.strip().replace("bioquad_sim", SIM, 1) + " --quiet --summary -",
                                              shell=True, capture_output=True, text=True)
            for how, r in flown.items():
                with self.subTest(flight=flight, how=how):
                    self.assertEqual(r.returncode, 0, r.stderr)
                    summary = json.loads(r.stdout)
                    self.assertEqual(summary["noise_seed"], int(row["noise_seed"]))
                    self.assertEqual(summary["status"], row["status"])
                    self.assertEqual(summary["samples"], int(row["samples"]))
                    self.assertEqual(summary["t_end_s"], float(row["t_end_s"]))
                    # Both sides write the shortest text that round-trips: equal doubles are equal fields.
                    for key in metric_keys:
                        value = summary["metrics"][key]
                        if value is None:
                            self.assertEqual(row[key], "", key)
                        else:
                            self.assertEqual(float(row[key]), value, key)
        # The seed keys' range is [0, 2^63 - 1]: a file with 2^63 is refused, naming the key and the range.
        text = scenario.read_text().replace("\nseed = " + row["noise_seed"] + "  #", "\nseed = 9223372036854775808  #", 1)
        scenario.write_text(text)
        r = run(SIM, "--scenario", scenario, "--quiet")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn(": noise.seed: must be a whole number in [0, 2^63 - 1] (got 9223372036854775808)", r.stderr)

    def test_flights_on_a_turbulent_base_rerun_alone_with_their_own_seeds(self):
        # A base scenario with Dryden turbulence and the estimator on an IMU and a position sensor: every
        # flight has its own wind, IMU and position sensor seeds (before, every flight flew the base
        # scenario's turbulence field), in columns after noise_seed, and flies to its row alone from the
        # printed command and from --scenario-out.
        base = (SOURCE / "examples" / "scenarios" / "turbulence.toml").read_text()
        self.assertIn("\n[wind]", base)
        (self.dir / "turbulence.toml").write_text(base.replace("rate_hz = 10000", "rate_hz = 500"))
        spec = self.dir / "t.toml"
        spec.write_text('schema_version = 1\nscenario = "turbulence.toml"\nflights = 4\nseed = 3\nduration_s = 0.5\n'
                        'control_rate_hz = 500\ncontrollers = ["bb-fbsmc", "cb-fbsmc"]\n[[vary]]\n'
                        'key = "vehicle.mass_kg"\ndistribution = "uniform"\nmin = -0.1\nmax = 0.1\napply = "relative"\n')
        self.campaign(spec, "--out", self.dir / "rows.csv", "--quiet")
        rows = data_rows(self.dir / "rows.csv")
        header = rows[0].split(",")
        seeds = ["wind_seed", "imu_seed", "position_sensor_seed"]
        at = header.index("noise_seed")
        self.assertEqual(header[at:at + 5], ["noise_seed"] + seeds + ["status"])
        table = [dict(zip(header, r.split(","))) for r in rows[1:]]
        for col in seeds:
            values = {r[col] for r in table if r["controller"] == "bb-fbsmc"}
            self.assertEqual(len(values), 4, col)  # one per flight
            for r in table:
                self.assertLess(int(r[col]), 2**53, col)
                # both controllers of a flight fly its seeds
                self.assertEqual(r[col], next(o[col] for o in table if o["flight"] == r["flight"]), col)
        metric_keys = header[header.index("samples") + 1:header.index("reason")]
        flown_metrics = set()
        for row in table[:3]:
            flight, controller = row["flight"], row["controller"]
            scenario = self.dir / f"flight{flight}_{controller}.toml"
            cmd = self.campaign(spec, "--rerun", flight, "--controller", controller, "--scenario-out", scenario)
            for col, key in zip(seeds, ("wind.seed", "imu.seed", "position_sensor.seed")):
                self.assertIn(f" --set {key}={row[col]} ", cmd.stdout.replace("\n", " "))
            sections = scenario.read_text().split("\n[")
            for col, section in zip(seeds, ("wind]", "imu]", "position_sensor]")):
                table_text = next(t for t in sections if t.startswith(section))
                self.assertIn("\nseed = " + row[col] + "  #", table_text, col)
            flown = {"file": run(SIM, "--scenario", scenario, "--quiet", "--summary", "-"),
                     "command": subprocess.run(cmd.stdout.strip().replace("bioquad_sim", SIM, 1) +
                                               " --quiet --summary -", shell=True, capture_output=True, text=True)}
            for how, r in flown.items():
                with self.subTest(flight=flight, controller=controller, how=how):
                    self.assertEqual(r.returncode, 0, r.stderr)
                    summary = json.loads(r.stdout)
                    self.assertEqual(summary["status"], row["status"])
                    self.assertEqual(summary["samples"], int(row["samples"]))
                    self.assertEqual(summary["t_end_s"], float(row["t_end_s"]))
                    for key in metric_keys:
                        value = summary["metrics"][key]
                        if value is None:
                            self.assertEqual(row[key], "", key)
                        else:
                            self.assertEqual(float(row[key]), value, key)
            flown_metrics.add(row["rms_position_error_m"])
        self.assertEqual(len(flown_metrics), 3)
        # The base scenario's seeds fly other numbers: the command without the derived seeds is not the row.
        words = cmd.stdout.split()
        drop = {i for i, w in enumerate(words) if w == "--set" and words[i + 1].split("=")[0].endswith(".seed")}
        bare = [w for i, w in enumerate(words) if i not in drop and i - 1 not in drop]
        self.assertEqual(len(bare), len(words) - 6)
        r = run(SIM, *bare[1:], "--quiet", "--summary", "-")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotEqual(json.loads(r.stdout)["metrics"]["rms_position_error_m"], float(row["rms_position_error_m"]))

    def test_trajectories_of_failed_flights_and_progress_lines(self):
        # The start is 8 m off the helix: the largest error is 8 m plus a few micrometres that depend on the
        # sampled mass and the controller (measured: 8.0000001-8.0000094 m), so this bound fails some flights.
        spec = self.spec(flights=6, max_error=8.000005)
        out = self.dir / "rows.csv"
        r = self.campaign(spec, "--out", out, "--trajectories", "failed")
        rows = data_rows(out)
        header = rows[0].split(",")
        failed = {(int(x[0]), x[1]) for x in (r.split(",") for r in rows[1:]) if x[header.index("pass")] == "false"}
        files = {p.name for p in (self.dir / "rows.csv.trajectories").glob("*.csv")}
        self.assertEqual(files, {f"flight{f}_{c}.csv" for f, c in failed})
        self.assertGreater(len(failed), 0)
        self.assertLess(len(failed), 12)
        self.assertIn("bioquad_campaign: 12/12 rows (100.0 %)", r.stderr)  # stderr is a pipe: plain lines
        for name in files:
            text = (self.dir / "rows.csv.trajectories" / name).read_text()
            self.assertTrue(text.startswith("# bioquad_version="))
            self.assertIn("# end=complete", text)


if __name__ == "__main__":
    unittest.main()
