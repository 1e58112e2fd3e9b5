#!/usr/bin/env python3
"""What was live when a heaptrack run stopped, by the innermost frame of our
code (or of the libraries we call: OpenMesh, Embree, ImGui, meshoptimizer),
in bytes per vertex: the attribution of docs/performance.md, Viewer memory.

Usage:
  heaptrack_print -f RUN.zst -F STACKS --flamegraph-cost-type leaked
  docs/bench/heaptrack-live.py STACKS VERTICES [ROWS]
STACKS is heaptrack's folded stacks (one "frame;frame;... bytes" per line).
Allocations with none of those frames above them (Mesa, X, libc) are listed
by their innermost frame, marked "(other)".
"""
import collections
import sys

OURS = ("bmd::", "OpenMesh", "meshopt", "rtc", "ImGui")

stacks, vertices = sys.argv[1], int(sys.argv[2])
rows = int(sys.argv[3]) if len(sys.argv) > 3 else 30
live = collections.Counter()
with open(stacks) as f:
    for line in f:
        stack, _, n = line.rstrip().rpartition(" ")
        frames = stack.split(";")
        key = next((fr for fr in reversed(frames) if fr.startswith(OURS) or "bmd::" in fr), None)
        live[key[:150] if key else "(other) " + frames[-1][:80]] += int(n)
total = sum(live.values())
print(f"live {total / 1e6:.1f} MB, {total / vertices:.1f} bytes per vertex")
for key, n in live.most_common(rows):
    print(f"{n / vertices:8.1f}  {key}")
