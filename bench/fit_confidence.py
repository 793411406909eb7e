#!/usr/bin/env python3
"""Refits the reported confidence's Platt scaling on an `ilnet eval` run.

The reported score is sigmoid(slope * m + offset) of the final box's margin m
(IlnetParams::confidence_slope / confidence_offset). This reads every
per-frame score of one tracker's runs (all seeds) in an eval output folder,
recovers m from the score under the slope and offset the run used, and fits
new ones by logistic regression (Newton's method) of "the box overlaps the
ground truth" (IoU > 0) on m, over the frames that had a candidate (score >
0). It prints the fit and a reliability table (per score bin: frames, the
fraction on the target under the old and the new scaling).

    python3 bench/fit_confidence.py EVAL_OUT DATASET [--tracker ilnet]
        [--slope 0.0985 --offset 0.347]  # the scaling the run used (the default's; older builds: 0.0955, 1.025, 0.105, 1.29 or 0.0675, 0.99)

Only the Python standard library; the dataset is an OTB-layout folder (a
sequence may be a file holding the relative path of its folder, as in
../shared/data/dev).
"""
import argparse
import json
import math
import os
import sys


def read_boxes(path):
    boxes = []
    with open(path) as f:
        for line in f:
            parts = [p for p in line.replace("\t", ",").replace(" ", ",").strip().split(",") if p]
            if parts:
                boxes.append([float(p) for p in parts[:4]])
    return boxes


def overlaps(a, b):
    """True when boxes a and b (x, y, w, h) share any area."""
    if a[2] <= 0 or a[3] <= 0 or b[2] <= 0 or b[3] <= 0:
        return False
    return min(a[0] + a[2], b[0] + b[2]) > max(a[0], b[0]) and min(a[1] + a[3], b[1] + b[3]) > max(a[1], b[1])


def sequence_folder(dataset, name):
    path = os.path.join(dataset, name)
    if os.path.isfile(path):  # a link written as a file holding the relative path
        with open(path) as f:
            path = os.path.normpath(os.path.join(dataset, f.read().strip()))
    return path


def stats_files(out, tracker):
    for root, _, files in os.walk(os.path.join(out, tracker)):
        for name in sorted(files):
            if name.endswith(".stats.json"):
                yield os.path.join(root, name), os.path.join(root, name[: -len(".stats.json")] + ".txt")


def samples(out, dataset, tracker, slope, offset):
    """(margin, on target) of every frame with a candidate."""
    pairs = []
    for stats_path, boxes_path in stats_files(out, tracker):
        seq = os.path.basename(boxes_path)[:-4]
        gt_path = os.path.join(sequence_folder(dataset, seq), "groundtruth_rect.txt")
        if not os.path.exists(gt_path):
            sys.exit(f"fit_confidence: {gt_path}: no ground truth for {stats_path}")
        try:
            with open(stats_path) as f:
                frames = json.load(f)["per_frame"]
            gt, boxes = read_boxes(gt_path), read_boxes(boxes_path)
            if not isinstance(frames, list):
                raise ValueError("per_frame is not a list")
        except (OSError, ValueError, KeyError, TypeError) as e:
            sys.exit(f"fit_confidence: {stats_path} (or its boxes / ground truth): unreadable: {e}")
        for fr in frames[1:]:
            if not isinstance(fr, dict) or not isinstance(fr.get("frame"), int):
                sys.exit(f"fit_confidence: {stats_path}: a per_frame entry without a frame number")
            i, s = fr["frame"] - 1, fr.get("score")
            if s is not None and not isinstance(s, (int, float)):
                sys.exit(f"fit_confidence: {stats_path}: frame {fr['frame']}: score is not a number")
            if s is None or s <= 0 or s >= 1 or i >= len(gt) or i >= len(boxes):
                continue
            if not all(math.isfinite(v) for v in gt[i]) or gt[i][2] <= 0:
                continue  # target absent or unannotated
            margin = (math.log(s / (1 - s)) - offset) / slope
            pairs.append((margin, overlaps(gt[i], boxes[i])))
    return pairs


def sigmoid(z):
    return 1 / (1 + math.exp(-max(-60.0, min(60.0, z))))


def fit(pairs, iterations=50):
    """Logistic regression y ~ sigmoid(a m + b) by Newton's method."""
    a, b = 0.0, 0.0
    for _ in range(iterations):
        ga = gb = haa = hab = hbb = 0.0
        for m, y in pairs:
            p = sigmoid(a * m + b)
            r, w = p - y, p * (1 - p)
            ga, gb = ga + r * m, gb + r
            haa, hab, hbb = haa + w * m * m, hab + w * m, hbb + w
        det = haa * hbb - hab * hab
        if det <= 0:
            break
        da, db = (hbb * ga - hab * gb) / det, (haa * gb - hab * ga) / det
        a, b = a - da, b - db
        if abs(da) < 1e-10 and abs(db) < 1e-10:
            break
    return a, b


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("dataset")
    ap.add_argument("--tracker", default="ilnet")
    ap.add_argument("--slope", type=float, default=0.0985)
    ap.add_argument("--offset", type=float, default=0.347)
    args = ap.parse_args()
    pairs = samples(args.out, args.dataset, args.tracker, args.slope, args.offset)
    if len(pairs) < 10 or all(y for _, y in pairs) or not any(y for _, y in pairs):
        sys.exit(f"fit_confidence: {args.out}: too few frames with a candidate, or only one outcome ({len(pairs)})")
    a, b = fit(pairs)
    print(f"frames with a candidate: {len(pairs)}, on the target: {sum(y for _, y in pairs)}")
    print(f"fit: confidence_slope={a:.4g} confidence_offset={b:.4g} (was {args.slope:g}, {args.offset:g})")
    print("| score bin | frames (old) | on target (old) | frames (new) | on target (new) |")
    print("|---|---|---|---|---|")
    bins = []  # per scaling: the on-target flags of each tenth of the score range
    for sa, sb in ((args.slope, args.offset), (a, b)):
        bins.append([[] for _ in range(10)])
        for m, y in pairs:
            bins[-1][min(9, int(sigmoid(sa * m + sb) * 10))].append(y)
    for k in range(10):
        row = [f"{k / 10:.1f}-{(k + 1) / 10:.1f}"]
        for ys in (bins[0][k], bins[1][k]):
            row += [str(len(ys)), f"{sum(ys) / len(ys):.3f}" if ys else "-"]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
