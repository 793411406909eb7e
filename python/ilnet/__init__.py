"""ilnet: fast CNN single-object trackers (ILNET, MDNet_N) on the CPU.

A thin layer over the C++ library. Boxes are (x, y, w, h) in box-file
coordinates (1-based, as OTB ground truth and ``ilnet track -o`` write them):
give a tracker the first ground-truth line and compare what it returns with
the ground truth directly. Frames are HxWx3 uint8 numpy arrays, BGR as OpenCV
reads them; pass ``rgb=True`` for PIL / got10k images.

    import cv2, ilnet
    t = ilnet.create_tracker("ilnet", seed=0)
    t.init(cv2.imread("0001.jpg"), (x, y, w, h))
    r = t.update(cv2.imread("0002.jpg"))   # r.box, r.score, r.located

Trackers in several threads can share one network: ``m = ilnet.load_model(
"mobilenetv3")`` once, then ``create_tracker("ilnet", model=m)`` in each.
"""
from collections import namedtuple

from ._ilnet import (Error, Model, default_models_dir, default_tracker_name, format_box, is_randomised,
                     load_model, read_box_file, tracker_names)
from . import _ilnet

__all__ = ["Error", "Model", "load_model", "Tracker", "TrackResult", "ScoreMap", "create_tracker", "tracker_names",
           "tracker_params", "default_tracker_name", "default_models_dir", "is_randomised", "read_box_file",
           "format_box", "score", "evaluate", "track"]

TrackResult = namedtuple("TrackResult", ["box", "score", "located"])
TrackResult.__doc__ = """One frame's result: box (x, y, w, h) in box-file coordinates; score, the
confidence in [0, 1] or None for trackers without one; located, False when the tracker
lost the target (the box is then the last located one)."""

ScoreMap = namedtuple("ScoreMap", ["name", "probability", "area"])
ScoreMap.__doc__ = """One step's candidate scores (Tracker.score_maps()): name (ILNET: "coarse",
"fine", "trusted"); probability, a rows x cols float32 array of the object head's
probabilities, NaN where no candidate was scored; area (x, y, w, h), the image area the
grid covers in box-file coordinates, cell (0, 0) at its top left."""


def _params(params):
    out = {}
    for name, value in (params or {}).items():
        out[str(name)] = ("true" if value else "false") if isinstance(value, bool) else str(value)
    return out


class Tracker:
    """A tracker built by name (``tracker_names()``); see create_tracker()."""

    def __init__(self, name=None, seed=0, params=None, backbone="", models_dir="", threads=0, model=None):
        self._t = _ilnet.Tracker(name or default_tracker_name(), int(seed), _params(params), backbone or "",
                                 str(models_dir or ""), int(threads), model)

    @property
    def name(self):
        return self._t.name

    @property
    def randomised(self):
        """True when the boxes depend on the seed."""
        return self._t.randomised

    @property
    def provides_score(self):
        return self._t.provides_score

    def init(self, frame, box, rgb=False):
        """Starts on ``frame`` at ``box`` (x, y, w, h, box-file coordinates)."""
        self._t.init(frame, tuple(float(v) for v in box), rgb)

    def update(self, frame, rgb=False):
        """Tracks into the next frame (of the init frame's size): a TrackResult."""
        r = self._t.update(frame, rgb)
        return TrackResult(r["box"], r["score"], r["located"])

    def stage_times(self):
        """Accumulated seconds per stage (CNN trackers), keyed by stage name."""
        return self._t.stage_times()

    def score_maps(self):
        """The last update's candidate score maps, a list of ScoreMap. ILNET:
        "coarse" (13 x 13 while tracking, larger while lost), "fine" (10 x 10,
        absent on frames without a fine step) and "trusted" when the trusted
        place was searched. [] after init() and for trackers without maps."""
        return [ScoreMap(m["name"], m["probability"], m["area"]) for m in self._t.score_maps()]


def create_tracker(name=None, seed=0, params=None, backbone="", models_dir="", threads=0, model=None):
    """A tracker by name (default: the library's default, ILNET).

    seed fixes every random choice; params maps parameter names (see
    tracker_params(name)) to values; threads: OpenMP threads (0: the calling
    thread's setting); model: a load_model() network to share with other
    trackers (None: the tracker loads its own). Raises ilnet.Error for an
    unknown name or parameter.
    """
    return Tracker(name, seed, params, backbone, models_dir, threads, model)


def tracker_params(name):
    """{parameter: (default, help)} of a tracker."""
    return _ilnet.tracker_params(name)


def score(results, dataset, sequences=(), strict=False, format="auto"):
    """Scores of result folders by the dataset's own toolkit rules:
    ``results`` maps a name to a folder of <Seq>.txt; the summary ``ilnet
    score --json`` writes, as a dict (plus "warnings"). format: the
    dataset's layout ("auto", "otb", "uav123", "lasot", "got10k",
    "trackingnet", "vot")."""
    return _ilnet.score({str(k): str(v) for k, v in results.items()}, str(dataset), list(sequences), strict, format)


def evaluate(dataset, trackers, out, sequences=(), seeds=1, first_seed=0, jobs=1, threads=0, params=None,
             backbone="", models_dir="", external=None, resume=False, shard=None, merge=None, format="auto",
             exports=()):
    """``ilnet eval``: runs the trackers over a dataset into ``out`` and returns
    summary.json as a dict.

    resume: skip the runs already complete in ``out``; shard=(k, n): run only
    the k-th of n parts (no summary is written; the dict has no trackers);
    merge: shard folders to merge into ``out`` instead of tracking (dataset
    and trackers may then be None: the shards' own are used); format: the
    dataset's layout, as for score(); exports: server formats ("got10k",
    "trackingnet") written under ``out``/export/ besides the dataset's own."""
    if isinstance(trackers, str):
        trackers = [trackers]
    shard_k, shard_n = shard if shard is not None else (1, 1)
    return _ilnet.evaluate(str(dataset or ""), list(trackers or []), str(out), list(sequences), int(seeds),
                           int(first_seed), int(jobs), int(threads), _params(params), backbone or "",
                           str(models_dir or ""), {str(k): str(v) for k, v in (external or {}).items()},
                           bool(resume), int(shard_k), int(shard_n), [str(d) for d in (merge or [])], str(format),
                           [str(e) for e in exports])


def track(frames, init_box, tracker=None, seed=0, rgb=False, **options):
    """pysot / pytracking style: runs a tracker over ``frames`` (arrays, or
    image paths read with OpenCV) from ``init_box`` in the first one.
    Returns (boxes, times): one box per frame (the first is init_box) and the
    seconds each frame took."""
    import time
    t = tracker if isinstance(tracker, Tracker) else create_tracker(tracker, seed=seed, **options)
    boxes, times = [], []
    for i, frame in enumerate(frames):
        if isinstance(frame, str):
            import cv2
            path, frame = frame, cv2.imread(frame, cv2.IMREAD_COLOR)
            if frame is None:
                raise Error("%s: cannot be read as an image" % path)
        start = time.perf_counter()
        if i == 0:
            t.init(frame, init_box, rgb=rgb)
            boxes.append(tuple(float(v) for v in init_box))
        else:
            boxes.append(t.update(frame, rgb=rgb).box)
        times.append(time.perf_counter() - start)
    return boxes, times
