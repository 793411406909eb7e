"""Adapters that let the benchmark toolkits run ilnet unchanged.

got10k-toolkit (OTB, GOT-10k, LaSOT, VOT, UAV123 experiments)::

    from got10k.experiments import ExperimentOTB
    from ilnet.toolkits import GOT10kTracker
    ExperimentOTB("data/OTB", version=2015).run(GOT10kTracker("ilnet", seed=0))

pysot / pytracking style loops use ilnet.track(frames, init_box).
"""
import time

import numpy as np

from . import create_tracker

try:  # a real subclass when the toolkit is installed, the same interface when not
    from got10k.trackers import Tracker as _Got10kBase
except ImportError:  # pragma: no cover - depends on the environment
    class _Got10kBase:
        def __init__(self, name, is_deterministic=False):
            self.name = name
            self.is_deterministic = is_deterministic


class GOT10kTracker(_Got10kBase):
    """got10k.trackers.Tracker-compatible: ``name``, ``is_deterministic``,
    ``init(image, box)``, ``update(image) -> box`` and ``track(img_files, box)``.

    Images are PIL images or RGB arrays, as got10k reads them; boxes are what
    the toolkit reads from its ground truth and writes back, (x, y, w, h).
    A fixed seed makes the tracker deterministic. ``last`` holds the last
    update's ilnet.TrackResult (its score and located flag)."""

    def __init__(self, tracker="ilnet", seed=0, name=None, **options):
        self._tracker = create_tracker(tracker, seed=seed, **options)
        super().__init__(name=name or self._tracker.name, is_deterministic=True)
        self.last = None

    @staticmethod
    def _array(image):
        a = np.asarray(image)
        if a.ndim == 2:
            a = np.repeat(a[:, :, None], 3, axis=2)
        return np.ascontiguousarray(a[:, :, :3], dtype=np.uint8)

    def init(self, image, box):
        self._tracker.init(self._array(image), box, rgb=True)

    def update(self, image):
        self.last = self._tracker.update(self._array(image), rgb=True)
        return np.array(self.last.box, dtype=float)

    def track(self, img_files, box, visualize=False):
        from PIL import Image
        boxes = np.zeros((len(img_files), 4))
        times = np.zeros(len(img_files))
        boxes[0] = box
        for f, img_file in enumerate(img_files):
            image = Image.open(img_file).convert("RGB")
            start = time.time()
            if f == 0:
                self.init(image, box)
            else:
                boxes[f] = self.update(image)
            times[f] = time.time() - start
        return boxes, times
