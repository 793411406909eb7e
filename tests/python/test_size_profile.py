"""Tests of bench/size_profile.py (the summary of `ilnet track --size-profile`
files): the best size and the curve's peak of known profiles, and a clear
error, never a traceback, for malformed files (a seeded fuzz among them)."""
import importlib.util
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.environ.get("ILNET_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SOURCE, "bench", "size_profile.py")
FACTORS = [1.05 ** k for k in range(-6, 7)]
HEADER = "frame," + ",".join(f"{f:.4f}" for f in FACTORS)


def load_script():
    spec = importlib.util.spec_from_file_location("size_profile", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def profile_peaking_at(k_peak, frames=40):
    """Lines of margins 20 - (k - k_peak)^2 over k = -6..6."""
    return [f"{i + 2}," + ",".join(f"{20 - (k - k_peak) ** 2:.4f}" for k in range(-6, 7)) for i in range(frames)]


class SizeProfileTest(unittest.TestCase):
    def setUp(self):
        self.module = load_script()
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, lines):
        path = os.path.join(self.dir.name, name)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        return path

    def test_best_size_peak_and_sharpness(self):
        factors, rows = self.module.read_profile(self.write("A.csv", [HEADER] + profile_peaking_at(3)))
        self.assertEqual(len(rows), 40)
        s = self.module.summarise(factors, rows)
        self.assertAlmostEqual(s["best_k"], 3.0, places=6)
        self.assertAlmostEqual(s["peak_k"], 3.0, places=6)
        # margin(0) - mean(margin(-4), margin(4)) = 11 - (-29 + 19) / 2
        self.assertAlmostEqual(s["sharpness"], 16.0, places=3)

    def test_the_command_prints_a_table_and_the_mean(self):
        a = self.write("A.csv", [HEADER] + profile_peaking_at(-2))
        b = self.write("B.csv", [HEADER] + profile_peaking_at(0))
        out = subprocess.run([sys.executable, SCRIPT, a, b], capture_output=True, text=True, check=True).stdout
        self.assertIn("| A | 40 | -2.0 | -2 |", out)
        self.assertIn("| B | 40 | +0.0 | +0 |", out)
        self.assertIn("mean |best k| over 2 sequence(s): first 30 frames 1.00, all frames 1.00", out)

    def test_frames_below_one_is_an_error(self):
        a = self.write("A.csv", [HEADER] + profile_peaking_at(0))
        r = subprocess.run([sys.executable, SCRIPT, a, "--frames", "0"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(r.stderr.strip(), "size_profile: error: --frames must be 1 or more, got 0")

    def test_malformed_files_are_named_errors(self):
        cases = {
            "empty": [],
            "no header": ["2,1,2,3"],
            "bad factor": ["frame,a,b"],
            "short line": [HEADER, "2,1,2"],
            "not numbers": [HEADER, "x," + ",".join(["1"] * 13)],
            "infinite": [HEADER, "2," + ",".join(["inf"] * 13)],
        }
        for name, lines in cases.items():
            path = self.write(name.replace(" ", "_") + ".csv", lines)
            with self.assertRaises(self.module.ProfileError, msg=name) as caught:
                self.module.read_profile(path)
            self.assertIn(path, str(caught.exception))
            r = subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True)
            self.assertEqual(r.returncode, 1, name)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn("size_profile: error:", r.stderr)

    def test_fuzzed_lines_parse_or_fail_cleanly(self):
        rng = random.Random(5)
        alphabet = "0123456789,.-+eEinfa \t"
        good = [HEADER] + profile_peaking_at(1, frames=3)
        for trial in range(300):
            lines = list(good)
            i = rng.randrange(len(lines))
            chars = list(lines[i])
            for _ in range(rng.randint(1, 4)):
                j = rng.randrange(len(chars) + 1)
                if chars and rng.random() < 0.5:
                    del chars[min(j, len(chars) - 1)]
                else:
                    chars.insert(j, rng.choice(alphabet))
            lines[i] = "".join(chars)
            path = self.write(f"f{trial}.csv", lines)
            try:
                factors, rows = self.module.read_profile(path)
            except self.module.ProfileError:
                continue
            self.assertTrue(all(len(m) == len(factors) for _, m in rows))
            self.assertTrue(all(math.isfinite(x) for _, m in rows for x in m))


if __name__ == "__main__":
    unittest.main()
