"""A region, as a person makes one: B for the brush, a drag on the surface
selects, "steps only here" keeps the steps to it, Save writes the region
file; two steps then give exactly what `bmd denoise --region FILE
--iterations 2` writes, and "Copy as command" names the file."""
import os
import shutil
import subprocess
import sys
import time

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def centre(r):
    return int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2)


click = g.click_widget


def main():
    a = g.parse_args(["--bmd"])
    if not a.bmd:
        print("SKIP: the bmd CLI is not built")
        sys.exit(0)
    work = os.path.join(a.workdir, "region")
    # A copy beside the work folder: the Region panel saves beside the mesh.
    shutil.rmtree(work + "-mesh", ignore_errors=True)
    os.makedirs(work + "-mesh")
    mesh = shutil.copy(a.mesh, work + "-mesh")
    proc, dump = g.open_studio(a.studio, mesh, work)

    def wait(pred, what, timeout=120):
        return g.wait_dump(dump, pred, timeout, what, proc)

    try:
        s = wait(lambda s: s["frame_ready"] and "region_header" in s["widgets"], "the window shows the panel")
        wid = g.find_window(proc.pid)
        click(wid, s, "region_header")
        s = wait(lambda s: "region_enabled" in s["widgets"], "the Region section opens")
        x, y = centre(s["view0"])
        g.xdo("mousemove", "--window", wid, x, y)
        g.xdo("key", "--window", wid, "b")
        s = wait(lambda s: s["brush"], "B turns the brush on")
        g.xdo("mousedown", "1")
        for dx in range(0, 40, 4):
            g.xdo("mousemove", "--window", wid, x + dx, y + dx // 2)
            time.sleep(0.03)
        g.xdo("mouseup", "1")
        s = wait(lambda s: s["selected"] > 0, "the drag selects vertices")
        n = s["selected"]
        g.check(n < s["vertices"] // 2, f"a part of the mesh: {n} of {s['vertices']} vertices")
        click(wid, s, "region_enabled")
        s = wait(lambda s: s["region_enabled"], "steps are kept to the region")
        click(wid, s, "region_save")
        s = wait(lambda s: s["region_file"] != "", "Save writes the region file")
        region = s["region_file"]
        n = s["selected"]  # as saved (the count above may predate the drag's last dabs)
        g.check(os.path.exists(region) and os.path.dirname(region) == os.path.realpath(work + "-mesh"),
                f"the file is beside the mesh: {region}")
        g.xdo("mousemove", "--window", wid, x, y)
        for _ in range(2):
            it = s["pane_b"]["iteration"]
            g.xdo("key", "--window", wid, "space")
            s = wait(lambda s, it=it: not s["busy"] and s["pane_b"]["iteration"] == it + 1, "a step")
        viewer_hash = s["positions_hash"]
        g.check("--region" in s["command"], f"Copy as command names the region: {s['command']}")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-1500:])

    out = os.path.join(work, "cli.ply")
    r = subprocess.run([a.bmd, "denoise", mesh, "-o", out, "--region", region, "--iterations", "2"],
                       capture_output=True, text=True, timeout=120)
    g.check(r.returncode == 0, f"bmd denoise --region runs: {r.stderr}")
    g.check(f"region: {n} vertices filtered" in r.stdout, f"the same {n} vertices: {r.stdout.splitlines()[0]}")
    dump2 = os.path.join(work, "cli.json")
    g.run_studio([a.studio, out, "--screenshot", os.path.join(work, "cli.png"), "--dump-state", dump2], work)
    cli_hash = g.read_dump(dump2)["positions_hash"]
    g.check(cli_hash == viewer_hash, f"the viewer's two steps are bmd denoise's bit for bit ({viewer_hash})")


g.main_wrapper(main)
