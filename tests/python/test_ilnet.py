"""Tests of the Python module (run by ctest: PYTHONPATH=<build>/python,
ILNET_CLI=<build>/ilnet, ILNET_SOURCE_DIR=<source>)."""
import json
import os
import subprocess
import tempfile
import threading
import unittest

import cv2
import numpy as np

import ilnet
from ilnet.toolkits import GOT10kTracker

CLI = os.environ.get("ILNET_CLI", "ilnet")
SHARED_COUPLE = os.path.join(os.environ.get("ILNET_SOURCE_DIR", "."), "..", "shared", "data", "otb", "Couple")
# Fewer first-frame samples, iterations and maps than the defaults, and
# smaller updates (tests/light_ilnet.params, as the C++ suite's
# light_ilnet_params()): the same code through the binding, a first frame
# several times cheaper. The CLI gets them as --param.
def _light_params():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "light_ilnet.params")
    with open(path) as f:
        lines = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    return dict(line.split("=", 1) for line in lines)


LIGHT = _light_params()
LIGHT_CLI = [a for k, v in LIGHT.items() for a in ("--param", "%s=%s" % (k, v))]


def light_tracker(**options):
    return ilnet.create_tracker("ilnet", params=LIGHT, **options)


def synthetic_frames(n=12, size=(240, 320)):
    """A textured square moving right and down over a textured background."""
    rng = np.random.default_rng(7)
    background = rng.integers(0, 120, size=size + (3,), dtype=np.uint8)
    target = rng.integers(100, 256, size=(40, 40, 3), dtype=np.uint8)
    frames = []
    for t in range(n):
        f = background.copy()
        x, y = 100 + 4 * t, 80 + 2 * t
        f[y:y + 40, x:x + 40] = target
        frames.append(f)
    return frames, (101.0, 81.0, 40.0, 40.0)  # box-file coordinates (1-based)


def write_sequence(folder, frames):
    os.makedirs(os.path.join(folder, "img"))
    for i, f in enumerate(frames):
        cv2.imwrite(os.path.join(folder, "img", "%04d.png" % (i + 1)), f)


def track_all(tracker, frames, box, rgb=False):
    tracker.init(frames[0], box, rgb=rgb)
    return [box] + [tracker.update(f, rgb=rgb).box for f in frames[1:]]


class TrackerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.frames, cls.box = synthetic_frames()
        cls.alone = track_all(light_tracker(seed=3), cls.frames, cls.box)
        # The CLI on the same frames, seed and parameters, once for the tests
        # that compare with it: its box lines and its --stats' frames.
        with tempfile.TemporaryDirectory() as d:
            write_sequence(os.path.join(d, "seq"), cls.frames)
            out, stats = os.path.join(d, "boxes.txt"), os.path.join(d, "stats.json")
            subprocess.run([CLI, "track", os.path.join(d, "seq"), "--init", ",".join("%g" % v for v in cls.box),
                            "--seed", "3", "-o", out, "--stats", stats, "--no-progress"] + LIGHT_CLI,
                           check=True, capture_output=True)
            with open(out) as f:
                cls.cli_boxes = [line.strip() for line in f if line.strip()]
            with open(stats) as f:
                cls.cli_frames = json.load(f)["per_frame"]

    def test_follows_the_target(self):
        last = self.alone[-1]
        self.assertLess(abs(last[0] - (101 + 4 * 11)), 8)
        self.assertLess(abs(last[1] - (81 + 2 * 11)), 8)

    def test_result_fields(self):
        t = light_tracker(seed=3)
        t.init(self.frames[0], self.box)
        r = t.update(self.frames[1])
        self.assertEqual(len(r.box), 4)
        self.assertTrue(0.0 <= r.score <= 1.0)
        self.assertIsInstance(r.located, bool)
        self.assertTrue(t.randomised)
        self.assertIn("first_frame_training", t.stage_times())

    def test_same_seed_same_boxes_and_rgb_is_the_same_image(self):
        again = track_all(light_tracker(seed=3), self.frames, self.box)
        self.assertEqual(again, self.alone)
        rgb = [np.ascontiguousarray(f[:, :, ::-1]) for f in self.frames]
        self.assertEqual(track_all(light_tracker(seed=3), rgb, self.box, rgb=True), self.alone)

    def test_strided_views_are_read_as_their_pixels(self):
        padded = [np.pad(f, ((0, 0), (0, 0), (0, 1)))[:, :, :3] for f in self.frames]
        self.assertFalse(padded[0].flags["C_CONTIGUOUS"])
        self.assertEqual(track_all(light_tracker(seed=3), padded, self.box), self.alone)

    def test_same_boxes_as_the_cli(self):
        self.assertEqual(self.cli_boxes, [ilnet.format_box(b) for b in self.alone])

    def test_score_maps_are_the_grids_the_cli_reports(self):
        t = light_tracker(seed=3)
        t.init(self.frames[0], self.box)
        self.assertEqual(t.score_maps(), [], "no maps before the first update")
        best = []  # per frame 2..N: each map's best probability
        for i, f in enumerate(self.frames[1:], 2):
            box = t.update(f).box
            maps = {m.name: m for m in t.score_maps()}
            self.assertIn("coarse", maps)
            self.assertIn("fine", maps)
            coarse = maps["coarse"]
            self.assertEqual(coarse.probability.shape, (13, 13))  # grid_radius 6
            self.assertEqual(coarse.probability.dtype, np.float32)
            scored = coarse.probability[~np.isnan(coarse.probability)]
            self.assertTrue(np.all((scored >= 0) & (scored <= 1)))
            x, y, w, h = coarse.area  # box-file coordinates, as the box
            cx, cy = box[0] + box[2] / 2, box[1] + box[3] / 2
            self.assertTrue(x < cx < x + w and y < cy < y + h, "frame %d: the box outside the coarse grid" % i)
            best.append({n: float(np.nanmax(m.probability)) for n, m in maps.items()})
        # The CLI's --stats reports each map's best candidate (rounded to 1e-6).
        frames = self.cli_frames[1:]
        self.assertEqual(len(frames), len(best))
        for mine, cli in zip(best, frames):
            self.assertEqual(sorted(mine), sorted(cli["best_candidate"]))
            for name, p in mine.items():
                self.assertAlmostEqual(p, cli["best_candidate"][name], delta=1e-6)

    def test_a_new_init_clears_the_last_sequences_maps(self):
        t = light_tracker(seed=3)
        t.init(self.frames[0], self.box)
        t.update(self.frames[1])
        self.assertNotEqual(t.score_maps(), [])
        t.init(self.frames[0], self.box)
        self.assertEqual(t.score_maps(), [])

    def test_trackers_without_maps_give_an_empty_list(self):
        t = ilnet.create_tracker("csrt")
        t.init(self.frames[0], self.box)
        t.update(self.frames[1])
        self.assertEqual(t.score_maps(), [])

    @unittest.skipUnless(os.path.isdir(SHARED_COUPLE), "../shared/data/otb/Couple not present")
    def test_same_boxes_as_the_cli_on_a_real_sequence(self):
        gt = ilnet.read_box_file(os.path.join(SHARED_COUPLE, "groundtruth_rect.txt"))
        files = sorted(os.listdir(os.path.join(SHARED_COUPLE, "img")))[:15]
        frames = [cv2.imread(os.path.join(SHARED_COUPLE, "img", f)) for f in files]
        # One thread in both: where oneDNN's kernels are not thread-invariant
        # (AVX2), another team size rounds differently and 15 real frames
        # can amplify that into other boxes.
        boxes, times = ilnet.track(frames, gt[0], seed=1, threads=1, params=LIGHT)
        self.assertEqual(len(times), len(frames))
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "boxes.txt")
            subprocess.run([CLI, "track", SHARED_COUPLE, "--seed", "1", "--max-frames", "15", "-o", out,
                            "--threads", "1", "--no-progress"] + LIGHT_CLI, check=True, capture_output=True)
            with open(out) as f:
                cli = [line.strip() for line in f if line.strip()]
        self.assertEqual(cli, [ilnet.format_box(b) for b in boxes])

    def test_two_trackers_sharing_one_model_in_two_threads_give_the_boxes_of_one_alone(self):
        model = ilnet.load_model("mobilenetv3")
        self.assertEqual(model.name, "mobilenetv3")
        results = [None, None]

        def run(k):
            results[k] = track_all(light_tracker(seed=3, threads=1, model=model), self.frames,
                                   self.box)
        threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(results, [self.alone, self.alone])

    def test_got10k_adapter(self):
        from PIL import Image
        t = GOT10kTracker("ilnet", seed=3, params=LIGHT)
        self.assertEqual(t.name, "ilnet")
        self.assertTrue(t.is_deterministic)
        t.init(Image.fromarray(self.frames[0][:, :, ::-1].copy()), self.box)
        box = t.update(Image.fromarray(self.frames[1][:, :, ::-1].copy()))
        self.assertEqual(tuple(box), self.alone[1])
        with tempfile.TemporaryDirectory() as d:
            write_sequence(d, self.frames[:4])
            files = [os.path.join(d, "img", f) for f in sorted(os.listdir(os.path.join(d, "img")))]
            boxes, times = GOT10kTracker("ilnet", seed=3, params=LIGHT).track(files, self.box)
        self.assertEqual([tuple(b) for b in boxes], self.alone[:4])
        self.assertEqual(len(times), 4)


class ErrorTest(unittest.TestCase):
    def setUp(self):
        self.frames, self.box = synthetic_frames(3)

    def assertError(self, text, fn, *args, **kwargs):
        with self.assertRaises(ilnet.Error) as c:
            fn(*args, **kwargs)
        self.assertIn(text, str(c.exception))

    def test_errors_raise_ilnet_error_with_the_message(self):
        self.assertTrue(issubclass(ilnet.Error, RuntimeError))
        self.assertError("unknown tracker 'nosuch'", ilnet.create_tracker, "nosuch")
        self.assertError("nosuch_param", ilnet.create_tracker, "ilnet", params={"nosuch_param": 1})
        t = ilnet.create_tracker("csrt")
        self.assertError("before init", t.update, self.frames[0])
        self.assertError("init box", t.init, self.frames[0], (400, 400, 10, 10))
        self.assertError("uint8", t.init, self.frames[0].astype(np.float32), self.box)
        self.assertError("HxWx3", t.init, self.frames[0][:, :, 0], self.box)
        self.assertError("empty", t.init, np.zeros((0, 5, 3), np.uint8), self.box)
        t.init(self.frames[0], self.box)
        self.assertError("differs from the init frame", t.update, self.frames[0][:100])
        self.assertError("cannot be read", ilnet.track, ["/nonexistent/0001.jpg"], self.box)

    def test_params_by_name(self):
        params = ilnet.tracker_params("ilnet")
        self.assertIn("redetection", params)
        t = ilnet.create_tracker("ilnet", seed=0, params={"redetection": False, "fine_grid": 6})
        self.assertEqual(t.name, "ilnet")


class EvaluateTest(unittest.TestCase):
    def test_evaluate_and_score_give_the_cli_summary(self):
        frames, box = synthetic_frames(8)
        with tempfile.TemporaryDirectory() as d:
            seq = os.path.join(d, "data", "Square")
            write_sequence(seq, frames)
            with open(os.path.join(seq, "groundtruth_rect.txt"), "w") as f:
                for t in range(8):
                    f.write("%d,%d,40,40\n" % (101 + 4 * t, 81 + 2 * t))
            summary = ilnet.evaluate(os.path.join(d, "data"), ["csrt"], os.path.join(d, "out"))
            self.assertEqual(list(summary["trackers"]), ["csrt"])
            self.assertGreater(summary["trackers"]["csrt"]["auc"], 0.5)
            scored = ilnet.score({"csrt": os.path.join(d, "out", "csrt")}, os.path.join(d, "data"))
            self.assertEqual(scored["trackers"]["csrt"]["auc"], summary["trackers"]["csrt"]["auc"])
            subprocess.run([CLI, "score", "-d", os.path.join(d, "data"), "-r", "csrt=" + os.path.join(d, "out", "csrt"),
                            "--json", os.path.join(d, "cli.json")], check=True, capture_output=True)
            import json
            with open(os.path.join(d, "cli.json")) as f:
                cli = json.load(f)
            scored.pop("warnings")
            self.assertEqual(scored, cli)
            # Two shards and their merge give that summary too, and --resume runs nothing new.
            for k in (1, 2):
                part = ilnet.evaluate(os.path.join(d, "data"), ["csrt", "kcf"], os.path.join(d, "s%d" % k),
                                      shard=(k, 2))
                self.assertEqual(part["trackers"], {})
            merged = ilnet.evaluate(None, None, os.path.join(d, "merged"),
                                    merge=[os.path.join(d, "s1"), os.path.join(d, "s2")])
            self.assertEqual(merged["trackers"]["csrt"]["auc"], summary["trackers"]["csrt"]["auc"])
            self.assertEqual(sorted(merged["trackers"]), ["csrt", "kcf"])
            again = ilnet.evaluate(os.path.join(d, "data"), ["csrt"], os.path.join(d, "out"), resume=True)
            self.assertEqual(again["trackers"]["csrt"]["auc"], summary["trackers"]["csrt"]["auc"])
            with self.assertRaises(ilnet.Error):
                ilnet.evaluate(None, None, os.path.join(d, "m2"), merge=[os.path.join(d, "s1")])
            # The layout by name, and the server exports: an OTB folder is no LaSOT one.
            with self.assertRaisesRegex(ilnet.Error, "contains no lasot sequences"):
                ilnet.evaluate(os.path.join(d, "data"), ["csrt"], os.path.join(d, "o2"), format="lasot")
            with self.assertRaisesRegex(ilnet.Error, "contains no vot sequences"):
                ilnet.score({"csrt": os.path.join(d, "out", "csrt")}, os.path.join(d, "data"), format="vot")
            ilnet.evaluate(os.path.join(d, "data"), ["csrt"], os.path.join(d, "o3"), exports=["trackingnet"])
            with open(os.path.join(d, "o3", "export", "trackingnet", "csrt", "Square.txt")) as f:
                self.assertEqual(len(f.read().splitlines()), 8)


if __name__ == "__main__":
    unittest.main()
