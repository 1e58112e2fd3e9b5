"""A bad file never costs the current mesh: the viewer opens a good mesh, then
(test hook --then-open, the same path as File > Open and drag-and-drop) a
broken one; it must stay alive, keep the old mesh and name the file in the
status line. Scripted mode must fail with a message and no PNG."""
import os
import sys
import subprocess
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import guitest as g  # noqa: E402


def main():
    a = g.parse_args()
    work = os.path.join(a.workdir, "badfile")
    os.makedirs(work, exist_ok=True)
    bad = os.path.join(work, "broken-mesh.obj")
    with open(bad, "w") as f:
        f.write("v 0 0 0\nv 1 0 0\nv this is not a number\nf 1 2 7\n")
    dump = os.path.join(work, "state.json")
    if os.path.exists(dump):
        os.remove(dump)

    proc = subprocess.Popen([a.studio, a.mesh, "--then-open", bad, "--dump-state", dump, "--no-confirm"],
                            cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        s = g.wait_dump(dump, lambda s: s["vertices"] > 0 and not s["busy"], 60, "good mesh loaded", proc)
        good_vertices, good_hash, good_path = s["vertices"], s["positions_hash"], s["mesh_path"]
        s = g.wait_dump(dump, lambda s: "broken-mesh.obj" in s["status"] and s["status_is_error"], 60, "error status for the bad file", proc)
        g.check(s["status_is_error"], f"the status line reports an error: {s['status']}")
        time.sleep(1.0)
        g.check(proc.poll() is None, "bmd-studio is still running after the bad file")
        s = g.read_dump(dump)
        g.check(s["vertices"] == good_vertices, f"the previous mesh stays ({s['vertices']} vertices)")
        g.check(s["mesh_path"] == good_path and s["positions_hash"] == good_hash, "same path and positions as before")
        # The error dialog is up; Ctrl+Q still quits (nothing unsaved).
        wid = g.find_window(proc.pid)
        g.xdo("mousemove", "--window", wid, 700, 400)
        g.xdo("key", "ctrl+q")
        t0 = time.time()
        while proc.poll() is None and time.time() - t0 < 20:
            time.sleep(0.1)
        g.check(proc.returncode == 0, f"Ctrl+Q quits cleanly (exit {proc.returncode})")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-2000:])

    out = os.path.join(work, "never.png")
    if os.path.exists(out):
        os.remove(out)
    rc, so, se = g.run_studio([a.studio, bad, "--screenshot", out], work)
    g.check(rc != 0, f"scripted run on the bad file exits non-zero ({rc})")
    g.check("broken-mesh.obj" in se, f"... with a message naming the file: {se.strip().splitlines()[-1] if se.strip() else ''}")
    g.check(not os.path.exists(out), "... and writes no PNG")


if __name__ == "__main__":
    g.main_wrapper(main)
