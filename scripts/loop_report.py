#!/usr/bin/env python3
"""How a run's closed skeleton looks frame by frame, as a user would measure it.

Reads NAME.####.obj (skeleton curves written by `skelmorph run`, a closed loop written with
each vertex once) from a run folder and prints, for the whole sequence: the turning angle at
the loop's first point against the largest turning angle at its other vertices (a seam would
stand out), and the largest move of a point between consecutive frames over the loop's
length (a jump would stand out).

    python3 scripts/loop_report.py out_ring_trefoil loop
"""
import glob
import math
import sys


def load(path):
    return [tuple(map(float, line.split()[1:4])) for line in open(path) if line.startswith("v ")]


def turning(p, i):
    n = len(p)
    a = [p[i % n][k] - p[(i - 1) % n][k] for k in range(3)]
    b = [p[(i + 1) % n][k] - p[i % n][k] for k in range(3)]
    c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    return math.degrees(math.atan2(math.sqrt(sum(x * x for x in c)), sum(x * y for x, y in zip(a, b))))


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: loop_report.py RUN_FOLDER SKELETON_NAME")
    files = sorted(glob.glob(f"{sys.argv[1]}/{sys.argv[2]}.[0-9][0-9][0-9][0-9].obj"))
    if not files:
        sys.exit(f"no {sys.argv[2]}.####.obj in {sys.argv[1]}")
    first, others, moves, prev, length = [], [], [], None, None
    for path in files:
        p = load(path)
        n = len(p)
        if length is None:
            length = sum(math.dist(p[i], p[(i + 1) % n]) for i in range(n))
        t = [turning(p, i) for i in range(n)]
        first.append(t[0])
        others.append(max(t[1:]))
        if prev is not None:
            moves.append((max(math.dist(a, b) for a, b in zip(p, prev)) / length, path))
        prev = p
    print(f"{len(files)} frames: the first point turns {min(first):.1f}-{max(first):.1f} deg, "
          f"the other vertices at most {min(others):.1f}-{max(others):.1f} deg a frame")
    for move, path in sorted(moves, reverse=True)[:3]:
        print(f"largest moves: {move:.3f} L into {path}")


if __name__ == "__main__":
    main()
