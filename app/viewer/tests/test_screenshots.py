"""Scripted screenshots of the default mesh: size, coverage, overlay colours,
and the split view (halves differ after iterations, identical without)."""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import guitest as g  # noqa: E402

W, H = 640, 400


def shot(a, name, *flags):
    out = os.path.join(a.workdir, name)
    if os.path.exists(out):
        os.remove(out)
    rc, so, se = g.run_studio([a.studio, a.mesh, "--screenshot", out, "--size", f"{W}x{H}", *flags], a.workdir)
    g.check(rc == 0, f"{name}: bmd-studio {' '.join(flags)} exits 0 (stderr: {se.strip()[-300:]})")
    w, h, bpp, rows = g.read_png(out)
    g.check((w, h) == (W, H), f"{name}: PNG is {w}x{h}, requested {W}x{H}")
    return bpp, rows


def px(rows, bpp, x, y):
    o = x * bpp
    return rows[y][o:o + bpp]


def main():
    a = g.parse_args()
    os.makedirs(a.workdir, exist_ok=True)

    # Coverage: with a transparent background, mesh pixels are the opaque ones.
    bpp, rows = shot(a, "shot-transparent.png", "--transparent", "--overlay", "none")
    g.check(bpp == 4, "transparent screenshot keeps an alpha channel")
    opaque = sum(1 for y in range(H) for x in range(W) if px(rows, bpp, x, y)[3] > 0)
    g.check(opaque > 0.10 * W * H, f"mesh covers {100 * opaque / (W * H):.1f}% of the pixels (> 10%)")
    g.check(opaque < 0.95 * W * H, "background stays transparent around the mesh")

    # Overlay: warm and cool pixels on the mesh (the legend in the lower right is excluded).
    bpp, rows = shot(a, "shot-curvature.png", "--overlay", "curvature")
    warm = cool = 0
    for y in range(H):
        for x in range(W):
            if x > W - 150 and y > H - 230:
                continue
            r, gg, b = px(rows, bpp, x, y)[:3]
            if r > b + 50 and r > gg + 30:
                warm += 1
            elif b > r + 50:
                cool += 1
    g.check(warm > 200, f"curvature overlay shows warm (red) pixels: {warm}")
    g.check(cool > 200, f"curvature overlay shows cool (blue) pixels: {cool}")

    # Without the overlay the mesh is neutral grey: no strong reds.
    bpp, rows = shot(a, "shot-plain.png", "--overlay", "none")
    warm_plain = sum(1 for y in range(H) for x in range(W - 150)
                     if (lambda p: p[0] > p[2] + 50 and p[0] > p[1] + 30)(px(rows, bpp, x, y)))
    g.check(warm_plain < warm / 10, f"no overlay: almost no warm pixels ({warm_plain})")

    def halves_diff(rows, bpp):
        half = W // 2
        band = 45  # the "before"/"after" labels differ by design
        diff = 0
        total = 0
        for y in range(band, H):
            row = rows[y]
            for x in range(0, half):
                lp = row[x * bpp:x * bpp + 3]
                rp = row[(x + half) * bpp:(x + half) * bpp + 3]
                total += 1
                if max(abs(lp[i] - rp[i]) for i in range(3)) > 3:
                    diff += 1
        return diff, total

    bpp, rows = shot(a, "shot-split-0.png", "--split", "--overlay", "curvature")
    d0, total = halves_diff(rows, bpp)
    # Identical up to rasteriser rounding: the right half's viewport offset can
    # flip the sub-pixel snap of a few edge samples (llvmpipe: ~5 pixels).
    g.check(d0 <= 0.0005 * total, f"split without iterations: halves identical ({d0} of {total} pixels differ)")

    bpp, rows = shot(a, "shot-split-3.png", "--split", "--overlay", "curvature", "--iterations", "3")
    d3, total = halves_diff(rows, bpp)
    g.check(d3 > 0.02 * total, f"split after 3 iterations: halves differ ({d3} of {total} pixels)")

    # Errors: a missing mesh and an existing output both fail with a message.
    rc, so, se = g.run_studio([a.studio, "/nonexistent/mesh.obj", "--screenshot",
                               os.path.join(a.workdir, "never.png")], a.workdir)
    g.check(rc != 0 and "nonexistent" in se, f"missing mesh: exit {rc}, message names the file")
    existing = os.path.join(a.workdir, "shot-plain.png")
    rc, so, se = g.run_studio([a.studio, a.mesh, "--screenshot", existing], a.workdir)
    g.check(rc != 0 and "exists" in se, "an existing --screenshot target is not overwritten silently")


if __name__ == "__main__":
    g.main_wrapper(main)
