"""The lasso, as a person uses it: L, then a drag around a part of the view
selects the vertices seen inside it; Ctrl and the same drag deselects them;
the same square flicked through its corners without a pause (moves that
arrive between two frames) selects the same vertices; with "through" ticked
the same drag also takes the vertices behind."""
import os
import sys
import time

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def main():
    a = g.parse_args()
    proc, dump = g.open_studio(a.studio, a.mesh, os.path.join(a.workdir, "lasso"))

    def wait(pred, what, timeout=120):
        return g.wait_dump(dump, pred, timeout, what, proc)

    def lasso(wid, x, y, r, ctrl=False):
        # A square around (x, y), drawn as a closed path.
        path = [(x - r, y - r), (x + r, y - r), (x + r, y + r), (x - r, y + r), (x - r, y - r + 4)]
        g.xdo("mousemove", "--window", wid, *path[0])
        time.sleep(0.1)
        if ctrl:
            g.xdo("keydown", "ctrl")
        g.xdo("mousedown", "1")
        for (x0, y0), (x1, y1) in zip(path, path[1:]):
            for k in range(1, 9):
                g.xdo("mousemove", "--window", wid, int(x0 + (x1 - x0) * k / 8), int(y0 + (y1 - y0) * k / 8))
                time.sleep(0.02)
        g.xdo("mouseup", "1")
        if ctrl:
            g.xdo("keyup", "ctrl")

    try:
        s = wait(lambda s: s["frame_ready"] and "region_header" in s["widgets"], "the window shows the panel")
        wid = g.find_window(proc.pid)
        g.click_widget(wid, s, "region_header")
        s = wait(lambda s: "region_lasso" in s["widgets"], "the Region section opens")
        r = s["view0"]
        x, y = int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2)
        g.xdo("mousemove", "--window", wid, x, y)
        g.xdo("key", "--window", wid, "l")
        s = wait(lambda s: s["lasso"] and not s["brush"], "L turns the lasso on")
        lasso(wid, x, y, 60)
        s = wait(lambda s: s["selected"] > 0 and "Lasso:" in s["status"], "the lasso selects what it encloses")
        front = s["selected"]
        g.check(front < s["vertices"] // 4, f"a part of the mesh: {front} of {s['vertices']} vertices")
        lasso(wid, x, y, 60, ctrl=True)
        s = wait(lambda s: s["selected"] == 0 and "deselected" in s["status"], "Ctrl and the same lasso deselects")
        g.xdo("mousemove", "--window", wid, x - 60, y - 60)
        time.sleep(0.1)
        corners = [(x + 60, y - 60), (x + 60, y + 60), (x - 60, y + 60), (x - 60, y - 56)]
        g.xdo("mousedown", "1", *[a for cx, cy in corners for a in ("mousemove", "--window", wid, cx, cy)],
              "mouseup", "1")
        s = wait(lambda s: s["selected"] > 0 and "Lasso:" in s["status"], "the quick lasso selects")
        g.check(s["selected"] == front, f"the quick stroke keeps its corners: {s['selected']} == {front}")
        lasso(wid, x, y, 60, ctrl=True)
        s = wait(lambda s: s["selected"] == 0 and "deselected" in s["status"], "and Ctrl deselects it again")
        g.click_widget(wid, s, "region_through")
        s = wait(lambda s: s["lasso_through"], "through is ticked")
        lasso(wid, x, y, 60)
        s = wait(lambda s: s["selected"] > 0 and "(through)" in s["status"], "the lasso selects through the mesh")
        g.check(s["selected"] > front, f"through takes the hidden vertices too: {s['selected']} > {front}")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-1500:])


g.main_wrapper(main)
