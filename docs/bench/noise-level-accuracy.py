#!/usr/bin/env python3
"""The whole-mesh noise level (`bmd info`'s "noise level" line) against the
truth, on noisy copies of clean meshes made with `bmd noise` (Gaussian along
the normals, seed 1) and on the shared benchmark pairs.

Usage: docs/bench/noise-level-accuracy.py BMD MESH_DIR OUT_DIR
  BMD       the bmd binary (build/app/cli/bmd)
  MESH_DIR  a folder with clean meshes *.obj and benchmark/*/{Noisy,Original}.obj
  OUT_DIR   scratch folder for the noisy meshes (the choose-without-reference
            script's folder will do: the same files)
The truth is the RMS distance between the noisy and the clean vertices (those
on a face) in mean edges of the noisy mesh, the unit `bmd info` prints. Prints
a Markdown table (clean reading, then reading / truth per level) and the
median and worst ratio over all noisy meshes.
"""
import glob, math, os, re, statistics, subprocess, sys

bmd, mesh_dir, out = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(out, exist_ok=True)

def level_of(path):
    r = subprocess.run([bmd, "info", path], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"bmd info {path} failed:\n{r.stderr}")
    m = re.search(r"^noise level: \S+ \(([0-9.e+-]+) mean edges", r.stdout, re.M)
    return float(m.group(1)) if m else float("nan")

def load(path):  # vertex positions and faces of an OBJ (what bmd noise writes)
    verts, faces = [], []
    for line in open(path, errors="replace"):
        if line.startswith("v "):
            verts.append(tuple(float(x) for x in line.split()[1:4]))
        elif line.startswith("f "):
            # 1-based, or negative: relative to the vertices read so far
            idx = [int(t.split("/")[0]) for t in line.split()[1:]]
            faces.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    return verts, faces

def truth(noisy, clean):
    n, faces = load(noisy)
    c, _ = load(clean)
    if len(n) != len(c) or not faces:
        sys.exit(f"{noisy} and {clean}: not a pair with faces ({len(n)} and {len(c)} vertices, {len(faces)} faces)")
    used = sorted({v for f in faces for v in f})
    # Polygons as fans, as bmd triangulates them: their diagonals are edges too.
    edges = set()
    for f in faces:
        for a, b in [(f[0], f[i]) for i in range(1, len(f))] + [(f[i], f[i + 1]) for i in range(1, len(f) - 1)]:
            edges.add((min(a, b), max(a, b)))
    mean_edge = sum(math.dist(n[a], n[b]) for a, b in edges) / len(edges)
    return math.sqrt(sum(math.dist(n[v], c[v]) ** 2 for v in used) / len(used)) / mean_edge

levels = (0.1, 0.2, 0.3)
ratios, rows = [], []
for clean in sorted(glob.glob(os.path.join(mesh_dir, "*.obj"))):
    name = os.path.splitext(os.path.basename(clean))[0]
    cells = [f"{level_of(clean):.3f}"]
    for level in levels:
        noisy = os.path.join(out, f"{name}-gauss-{level}.obj")
        if not os.path.exists(noisy):
            subprocess.run([bmd, "noise", clean, "-o", noisy, "--sigma-edges", str(level), "--seed", "1"],
                           check=True, capture_output=True)
        t, r = truth(noisy, clean), level_of(noisy)
        ratios.append(r / t)
        cells.append(f"{r:.3f} / {t:.3f} = {r / t:.2f}")
    rows.append(f"| {name} | " + " | ".join(cells) + " |")
for d in sorted(glob.glob(os.path.join(mesh_dir, "benchmark", "*"))):
    noisy, clean = os.path.join(d, "Noisy.obj"), os.path.join(d, "Original.obj")
    t, r = truth(noisy, clean), level_of(noisy)
    ratios.append(r / t)
    rows.append(f"| {os.path.basename(d)} | {level_of(clean):.3f} | {r:.3f} / {t:.3f} = {r / t:.2f} | | |")

print("| mesh | clean | " + " | ".join(f"{l} mean edges: read / truth" for l in levels) + " |")
print("|---|---|" + "---|" * len(levels))
print("\n".join(rows))
measured = [r for r in ratios if not math.isnan(r)]  # "not measured" reads NaN
print(f"\nreading / truth over {len(measured)} noisy meshes ({len(ratios) - len(measured)} not measured): "
      f"median {statistics.median(measured):.3f}, lowest {min(measured):.3f}, highest {max(measured):.3f}, "
      f"within 10 %: {sum(abs(r - 1) <= 0.10 for r in measured)}")
