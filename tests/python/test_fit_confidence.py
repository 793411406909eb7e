"""Tests of bench/fit_confidence.py (the confidence's Platt refit) on a
synthetic eval output whose frames are on the target with a known logistic
probability of the margin."""
import importlib.util
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.environ.get("ILNET_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SOURCE, "bench", "fit_confidence.py")


def load_script():
    spec = importlib.util.spec_from_file_location("fit_confidence", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_run(root, slope, offset, true_slope, true_offset, frames=4000, seed=3):
    """A dataset with one sequence and an eval output of tracker `t` whose
    scores were written under (slope, offset), its boxes on the target with
    probability sigmoid(true_slope * m + true_offset)."""
    rng = random.Random(seed)
    os.makedirs(os.path.join(root, "data", "S"))
    os.makedirs(os.path.join(root, "out", "t"))
    gt, boxes, per_frame = [], [], [{"frame": 1, "located": True, "ms": 1.0, "score": None}]
    gt.append("10,10,20,20")
    boxes.append("10,10,20,20")
    for i in range(2, frames + 1):
        m = rng.uniform(-40, 60)
        on = rng.random() < 1 / (1 + math.exp(-(true_slope * m + true_offset)))
        gt.append("10,10,20,20")
        boxes.append("12,12,20,20" if on else "100,100,20,20")
        per_frame.append({"frame": i, "located": True, "ms": 1.0, "score": 1 / (1 + math.exp(-(slope * m + offset)))})
    per_frame.append({"frame": frames + 1, "located": False, "ms": 1.0, "score": 0.0})  # no candidate: left out
    gt.append("10,10,20,20")
    boxes.append("100,100,20,20")
    with open(os.path.join(root, "data", "S", "groundtruth_rect.txt"), "w") as f:
        f.write("\n".join(gt) + "\n")
    with open(os.path.join(root, "out", "t", "S.txt"), "w") as f:
        f.write("\n".join(boxes) + "\n")
    with open(os.path.join(root, "out", "t", "S.stats.json"), "w") as f:
        json.dump({"per_frame": per_frame}, f)


class FitConfidence(unittest.TestCase):
    def test_recovers_the_logistic_relation_of_the_margin(self):
        fc = load_script()
        with tempfile.TemporaryDirectory() as root:
            write_run(root, slope=0.0675, offset=0.99, true_slope=0.1, true_offset=-0.5)
            pairs = fc.samples(os.path.join(root, "out"), os.path.join(root, "data"), "t", 0.0675, 0.99)
            self.assertEqual(len(pairs), 3999)  # the frame without a candidate (score 0) is left out
            a, b = fc.fit(pairs)
            self.assertAlmostEqual(a, 0.1, delta=0.015)
            self.assertAlmostEqual(b, -0.5, delta=0.2)

    def test_missing_ground_truth_is_a_one_line_error(self):
        with tempfile.TemporaryDirectory() as root:
            write_run(root, 0.0675, 0.99, 0.1, -0.5, frames=50)
            os.remove(os.path.join(root, "data", "S", "groundtruth_rect.txt"))
            r = subprocess.run([sys.executable, SCRIPT, os.path.join(root, "out"), os.path.join(root, "data"),
                                "--tracker", "t"], capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("groundtruth_rect.txt: no ground truth", r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1)

    def test_a_malformed_stats_file_is_a_one_line_error(self):
        for text in ("{", '{"per_frame": 3}', '{"per_frame": [{}, {"frame": "x"}]}',
                     '{"per_frame": [{}, {"frame": 2, "score": "high"}]}'):
            with tempfile.TemporaryDirectory() as root:
                write_run(root, 0.0675, 0.99, 0.1, -0.5, frames=50)
                with open(os.path.join(root, "out", "t", "S.stats.json"), "w") as f:
                    f.write(text)
                r = subprocess.run([sys.executable, SCRIPT, os.path.join(root, "out"), os.path.join(root, "data"),
                                    "--tracker", "t"], capture_output=True, text=True)
                self.assertNotEqual(r.returncode, 0, text)
                self.assertIn("S.stats.json", r.stderr, text)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, text + ": " + r.stderr)

    def test_a_run_without_frames_is_refused(self):
        with tempfile.TemporaryDirectory() as root:
            os.makedirs(os.path.join(root, "out", "t"))
            r = subprocess.run([sys.executable, SCRIPT, os.path.join(root, "out"), root, "--tracker", "t"],
                               capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("too few frames", r.stderr)


if __name__ == "__main__":
    unittest.main()
