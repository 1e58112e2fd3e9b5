#!/usr/bin/env python3
"""Load + save with and without attributes at 557K vertices.

Writes four files of the same geometry (bmd-bench's 557K-vertex mesh):
binary PLY with float x y z, the same plus float s t and uchar red green
blue, an OBJ of `v` and `f` lines, and the same plus per-vertex colours, `vt`
per corner and a material; then runs `bmd noise FILE -o OUT` (load, a cheap
noise pass, save with the attributes) on each, RUNS times, and prints the
median wall time and peak RSS of each, and the extra bytes per vertex.

usage: attributes.py BMD BMD_BENCH WORKDIR [RUNS] [OLD_BMD]
OLD_BMD (optional): another bmd binary timed on the same files, for a
before/after ratio.
"""
import array
import os
import statistics
import struct
import subprocess
import sys


def write_files(bench, work):
    base = os.path.join(work, "b557.ply")
    if not os.path.exists(base):
        subprocess.run([bench, "--write-mesh", base, "--quick"], check=True, capture_output=True)
    d = open(base, "rb").read()
    h = d.index(b"end_header\n") + 11
    head = d[:h].decode()
    nv = int(head.split("element vertex ")[1].split()[0])
    nf = int(head.split("element face ")[1].split()[0])
    v = array.array("d")
    v.frombytes(d[h:h + nv * 24])
    faces = d[h + nv * 24:]
    tri = [struct.unpack_from("<3i", faces, 13 * k + 1) for k in range(nf)]
    lo = [min(v[a::3]) for a in range(3)]
    hi = [max(v[a::3]) for a in range(3)]

    def unit(i, a):
        return (v[3 * i + a] - lo[a]) / (hi[a] - lo[a])

    for attrs in (False, True):
        out = bytearray(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                         "property float x\nproperty float y\nproperty float z\n" % nv).encode())
        if attrs:
            out += b"property float s\nproperty float t\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        out += ("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % nf).encode()
        for i in range(nv):
            out += struct.pack("<3f", v[3 * i], v[3 * i + 1], v[3 * i + 2])
            if attrs:
                out += struct.pack("<2f3B", unit(i, 0), unit(i, 1), *(int(255 * unit(i, a)) for a in range(3)))
        out += faces
        open(os.path.join(work, "attr.ply" if attrs else "plain.ply"), "wb").write(out)
    with open(os.path.join(work, "plain.obj"), "w") as o:
        o.write("".join("v %r %r %r\n" % (v[3 * i], v[3 * i + 1], v[3 * i + 2]) for i in range(nv)))
        o.write("".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in tri))
    with open(os.path.join(work, "attr.obj"), "w") as o:
        o.write("mtllib m.mtl\n")
        o.write("".join("v %r %r %r %.4f %.4f %.4f\n" % (v[3 * i], v[3 * i + 1], v[3 * i + 2], unit(i, 0),
                                                       unit(i, 1), unit(i, 2)) for i in range(nv)))
        o.write("".join("vt %.6f %.6f\n" % (unit(i, 0), unit(i, 1)) for i in range(nv)))
        o.write("usemtl a\n")
        o.write("".join("f %d/%d %d/%d %d/%d\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1) for a, b, c in tri))
    return nv


def measure(bmd, src, work, runs):
    ext = src.rsplit(".", 1)[1]
    walls, peaks = [], []
    for _ in range(runs):
        r = subprocess.run(["/usr/bin/time", "-f", "%e %M", bmd, "noise", src, "-o", os.path.join(work, "out." + ext),
                            "--sigma-edges", "0.01", "--overwrite"], capture_output=True, text=True, check=True)
        wall, peak = r.stderr.strip().splitlines()[-1].split()
        walls.append(float(wall))
        peaks.append(int(peak) * 1024)
    return statistics.median(walls), statistics.median(peaks)


def main():
    bmd, bench, work = sys.argv[1:4]
    runs = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    old = sys.argv[5] if len(sys.argv) > 5 else None
    os.makedirs(work, exist_ok=True)
    nv = write_files(bench, work)
    for fmt in ("ply", "obj"):
        rows = {}
        for kind in ("plain", "attr"):
            f = os.path.join(work, kind + "." + fmt)
            rows[kind] = measure(bmd, f, work, runs)
            line = "%s %-5s wall %.2f s  peak %.0f MB" % (fmt, kind, rows[kind][0], rows[kind][1] / 2**20)
            if old:
                ow, op = measure(old, f, work, runs)
                line += "   old: wall %.2f s (new/old %.2f)  peak %.0f MB" % (ow, rows[kind][0] / ow, op / 2**20)
            print(line, flush=True)
        print("%s extra peak with 5 attribute floats per vertex: %.0f bytes per vertex" %
              (fmt, (rows["attr"][1] - rows["plain"][1]) / nv))


main()
