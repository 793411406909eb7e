#!/usr/bin/env python3
"""Summarises `ilnet track --size-profile` files: how the object head ranks
sizes at the ground truth's centre.

Each file (one sequence) holds a header `frame,<factors>` and one line a
frame: the head's margins for boxes of the truth's centre and factor x its
size. Per file this prints the frames, the median over frames of the factor
the head scores highest (as k, the factor being 1.05^k: 0 means the head
prefers the true size, +3 a box 16% larger), the peak of the mean margin
curve, and how far the margin falls from the true size to 1.05^+-4 (the
head's sharpness in size), for the first `--frames` frames and all; then
the mean |k| over the files.

    python3 bench/size_profile.py OUT/*.csv [--frames 30]

Only the Python standard library. A file without a valid header or with a
malformed line is an error naming the file and the line.
"""
import argparse
import math
import os
import statistics
import sys


class ProfileError(Exception):
    pass


def read_profile(path):
    """(factors, [(frame, margins)]) of one --size-profile file."""
    with open(path) as f:
        lines = [line.rstrip("\n") for line in f]
    if not lines or not lines[0].startswith("frame,"):
        raise ProfileError(f"{path}:1: expected a header 'frame,<factors>'")
    try:
        factors = [float(x) for x in lines[0].split(",")[1:]]
    except ValueError:
        raise ProfileError(f"{path}:1: the factors are not numbers")
    if not factors or any(not (f > 0 and math.isfinite(f)) for f in factors):
        raise ProfileError(f"{path}:1: expected positive factors")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(factors) + 1:
            raise ProfileError(f"{path}:{number}: expected {len(factors) + 1} values, got {len(cells)}")
        try:
            frame = int(cells[0])
            margins = [float(x) for x in cells[1:]]
        except ValueError:
            raise ProfileError(f"{path}:{number}: not a frame number and margins")
        if any(not math.isfinite(m) for m in margins):
            raise ProfileError(f"{path}:{number}: a margin is not finite")
        rows.append((frame, margins))
    return factors, rows


def step_of(factor):
    """k of factor = 1.05^k, to 0.01 (the file holds the factors to 4 decimals)."""
    return round(math.log(factor) / math.log(1.05), 2)


def summarise(factors, rows):
    """Median best k, the mean curve's peak k and the sharpness of `rows`, or None."""
    if not rows:
        return None
    def step_of_highest(margins):
        return step_of(factors[max(range(len(factors)), key=lambda i: margins[i])])

    best = [step_of_highest(m) for _, m in rows]
    mean = [statistics.mean(m[i] for _, m in rows) for i in range(len(factors))]
    peak = step_of_highest(mean)
    centre = min(range(len(factors)), key=lambda i: abs(factors[i] - 1))
    sides = [i for i in range(len(factors)) if abs(abs(step_of(factors[i])) - 4) < 0.01]
    sharpness = mean[centre] - statistics.mean(mean[i] for i in sides) if sides else float("nan")
    return {"frames": len(rows), "best_k": statistics.median(best), "peak_k": peak, "sharpness": sharpness}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--frames", type=int, default=30, help="the first frames summarised apart (default 30)")
    args = parser.parse_args(argv)
    if args.frames < 1:
        raise ProfileError(f"--frames must be 1 or more, got {args.frames}")
    print("| sequence | frames | best k (first) | peak k (first) | sharpness (first) | best k (all) | peak k (all) |")
    print("|---|---|---|---|---|---|---|")
    first_ks, all_ks = [], []
    for path in args.files:
        try:
            factors, rows = read_profile(path)
        except (OSError, UnicodeDecodeError) as e:
            raise ProfileError(f"{path}: cannot read: {e}")
        first, every = summarise(factors, rows[: args.frames]), summarise(factors, rows)
        name = os.path.splitext(os.path.basename(path))[0]
        if not every:
            print(f"| {name} | 0 | - | - | - | - | - |")
            continue
        first_ks.append(abs(first["best_k"]))
        all_ks.append(abs(every["best_k"]))
        print(f"| {name} | {every['frames']} | {first['best_k']:+.1f} | {first['peak_k']:+.0f} | "
              f"{first['sharpness']:.1f} | {every['best_k']:+.1f} | {every['peak_k']:+.0f} |")
    if first_ks:
        print(f"\nmean |best k| over {len(first_ks)} sequence(s): first {args.frames} frames "
              f"{statistics.mean(first_ks):.2f}, all frames {statistics.mean(all_ks):.2f}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except ProfileError as e:
        print(f"size_profile: error: {e}", file=sys.stderr)
        sys.exit(1)
