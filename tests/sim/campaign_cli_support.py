"""What the campaign CLI tests share (test_campaign_cli.py, test_campaign_batch_cli.py): running a program
and the check that bad input is one line and exit status 2."""
import subprocess
import unittest


def run(*args, **kw):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)


class CampaignCliCase(unittest.TestCase):
    CAMPAIGN = None  # the bioquad_campaign executable, set by the test file

    def bad(self, args, words):
        """bioquad_campaign ARGS exits 2 with one line on stderr holding each of `words`."""
        r = run(self.CAMPAIGN, *args)
        self.assertEqual(r.returncode, 2, (args, r.stderr))
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        for w in words:
            self.assertIn(w, lines[0])
