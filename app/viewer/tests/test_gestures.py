"""A person's gestures on the real window, through xdotool: Ctrl+press-drag
picks the parameters, Space steps, Ctrl+Z undoes, F12 saves a screenshot,
left-drag rotates, wheel zooms, drags that start on the panel leave the camera
alone, Ctrl+S saves (and asks before replacing), Ctrl+Q asks while there are
unsaved changes and quits once there are none. Everything is read back from
--dump-state."""
import math
import os
import sys
import shutil
import subprocess
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import guitest as g  # noqa: E402

STEP_TIMEOUT = 60  # llvmpipe and a loaded CI box are slow


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return [x / n for x in a]


def project(state, p, view="view0"):
    """Window pixel of model point p, from the dumped camera (independent of the viewer's code)."""
    cam, r = state["camera"], state[view]
    eye, target, up = cam["eye"], cam["target"], unit(cam["up"])
    fwd = unit(sub(target, eye))
    right = unit(cross(fwd, up))
    rel = sub(p, eye)
    z = dot(rel, fwd)
    t = math.tan(math.radians(cam["fov"]) / 2)
    aspect = r["w"] / r["h"]
    nx = dot(rel, right) / (z * t * aspect)
    ny = dot(rel, up) / (z * t)
    return r["x"] + (nx + 1) / 2 * r["w"], r["y"] + (1 - ny) / 2 * r["h"]


def library_estimate(exe, mesh, *args):
    r = subprocess.run([exe, mesh, *map(str, args)], capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise g.Fail(f"{exe} failed: {r.stderr.strip()}")
    out = {}
    for line in r.stdout.splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            out[k.strip()] = float(v.split()[0])
    return out


def main():
    a = g.parse_args(["--estimate", "--bmd"])
    work = os.path.join(a.workdir, "gestures")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    dump = os.path.join(work, "state.json")
    # A copy, so "Save" writes beside it in the work dir, never into the sources.
    mesh = os.path.join(work, os.path.basename(a.mesh))
    shutil.copy(a.mesh, mesh)
    env = dict(os.environ, XDG_CONFIG_HOME=work)  # keep the user's recent-files list out of it
    proc = subprocess.Popen([a.studio, mesh, "--dump-state", dump, "--window", "1280x800",
                             "--screenshot-dir", work], cwd=work, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)
    try:
        run(a, proc, work, dump)
    finally:
        if proc.poll() is None:
            proc.kill()
        out = proc.communicate()[0]
        print("--- bmd-studio output ---\n" + (out or "")[-3000:])


def run(a, proc, work, dump):
    wait = lambda pred, what, t=STEP_TIMEOUT: g.wait_dump(dump, pred, t, what, proc)

    def settled(quiet=0.6, timeout=30):
        """The state once the camera has stopped changing (all queued motion handled)."""
        t0, last, since = time.time(), None, time.time()
        while time.time() - t0 < timeout:
            s = g.read_dump(dump)
            if s is not None and last is not None and s["camera"] == last["camera"]:
                if time.time() - since >= quiet:
                    return s
            else:
                since = time.time()
            last = s if s is not None else last
            time.sleep(0.1)
        raise g.Fail("camera never settled")
    s0 = wait(lambda s: s["frame_ready"] and s["vertices"] > 0 and not s["busy"], "mesh loaded")
    wid = g.find_window(proc.pid)
    v = s0["view0"]
    cx, cy = int(v["x"] + v["w"] / 2), int(v["y"] + v["h"] / 2)

    # --- pick: Ctrl held while pressing the left button, drag outward, release.
    def pick_drag(x0, y0, dx, dy, steps=6):
        g.xdo("mousemove", "--window", wid, x0, y0)
        time.sleep(0.3)
        g.xdo("keydown", "ctrl")
        g.xdo("mousedown", "1")
        time.sleep(0.3)
        g.xdo("keyup", "ctrl")
        for i in range(1, steps + 1):
            g.xdo("mousemove", "--window", wid, x0 + dx * i // steps, y0 + dy * i // steps)
            time.sleep(0.15)
        mid = g.read_dump(dump)
        g.xdo("mouseup", "1")
        return mid

    press = None
    for ox, oy in [(0, 0), (-60, 0), (60, 0), (0, 60), (0, -60), (-120, 40)]:
        mid = pick_drag(cx + ox, cy + oy, 40, 10)
        s = wait(lambda s: not s["picking"], "pick released")
        if s["pick_point"] is not None and s["status"].startswith("Picked"):
            press = (cx + ox, cy + oy)
            break
    g.check(press is not None, f"Ctrl+press on the mesh starts a pick ({s['status']})")
    g.check(mid is not None and mid["picking"], "dump shows picking=true while the button is down")
    release = (press[0] + 40, press[1] + 10)
    c, e = s["pick_point"], s["pick_end"]
    pc = project(s, c)
    pe = project(s, e)
    g.check(abs(pc[0] - press[0]) < 0.5 and abs(pc[1] - press[1]) < 0.5,
            f"pick centre {c} projects to the pressed pixel {press} (got {pc[0]:.2f},{pc[1]:.2f})")
    g.check(abs(pe[0] - release[0]) < 0.5 and abs(pe[1] - release[1]) < 0.5,
            f"radius end point projects to the release pixel {release} (got {pe[0]:.2f},{pe[1]:.2f})")
    radius = norm(sub(e, c))
    g.check(abs(s["sigma_c"] - radius) <= 1e-9 * radius, f"sigma_c {s['sigma_c']} = |centre - end| {radius}")
    g.check(abs(s["rho"] - 2 * s["sigma_c"]) <= 1e-12 * s["rho"], "rho = 2 sigma_c")
    b = s["pick_barycentric"]
    lib = library_estimate(a.estimate, a.mesh, s["pick_face"], b[0], b[1], b[2], repr(radius))
    g.check(abs(s["sigma_s"] - lib["sigma_s"]) <= 1e-9 * lib["sigma_s"],
            f"sigma_s {s['sigma_s']} = library estimate at the same surface point {lib['sigma_s']}")
    g.check(s["pick_vertex"] == int(lib["nearest_vertex"]) and s["pick_vertex"] >= 0,
            f"pick_vertex {s['pick_vertex']} is the library's nearest vertex")
    if a.bmd and os.path.exists(a.bmd):
        r = subprocess.run([a.bmd, "estimate", a.mesh, "--vertex", str(s["pick_vertex"]), "--radius", repr(radius)],
                           capture_output=True, text=True, timeout=60)
        vals = dict(l.split("=", 1) for l in r.stdout.split() if "=" in l)
        if r.returncode == 0 and "sigma_s" in vals:
            cli = float(vals["sigma_s"])
            # A vertex centre, not the surface point: close, not equal.
            g.check(abs(cli - s["sigma_s"]) <= 0.3 * s["sigma_s"],
                    f"`bmd estimate` at vertex {s['pick_vertex']}: sigma_s {cli} within 30% of {s['sigma_s']}")
        else:
            print("note: `bmd estimate` not usable here:", (r.stderr or r.stdout).strip()[:200])

    # Dragging off the mesh: the end point lies on the view plane through the centre.
    s_before = s
    pick_drag(press[0], press[1], 0, -int(v["h"]), steps=8)
    s = wait(lambda s: not s["picking"] and s["status"] != s_before["status"] or s["sigma_c"] != s_before["sigma_c"],
             "second pick released")
    if not s["pick_end_on_surface"]:
        fwd = unit(sub(s["camera"]["target"], s["camera"]["eye"]))
        off = dot(sub(s["pick_end"], s["pick_point"]), fwd)
        g.check(abs(off) < 1e-6 * max(1.0, s["sigma_c"]), "off the mesh, the radius is measured on the view plane")
        g.check(abs(s["sigma_c"] - norm(sub(s["pick_end"], s["pick_point"]))) < 1e-9 * s["sigma_c"],
                "sigma_c = distance on the view plane")
    else:
        print("note: second drag stayed on the surface")
    # Back to the first, smaller pick for the filter steps.
    pick_drag(press[0], press[1], 40, 10)
    s = wait(lambda s: not s["picking"] and abs(s["sigma_c"] - radius) < 1e-9 * radius, "first pick again")

    # --- camera: left-drag rotates, a drag that starts on the panel does not.
    eye0 = s["camera"]["eye"]
    g.xdo("mousemove", "--window", wid, 120, 700)
    g.xdo("mousedown", "1")
    for i in range(1, 6):
        g.xdo("mousemove", "--window", wid, 120 + 60 * i, 700)
        time.sleep(0.1)
    g.xdo("mouseup", "1")
    time.sleep(0.5)
    s = g.read_dump(dump)
    g.check(s["camera"]["eye"] == eye0, "a drag starting on the panel (ImGui wants the mouse) leaves the camera")
    g.xdo("mousemove", "--window", wid, cx, cy)
    g.xdo("mousedown", "1")
    for i in range(1, 6):
        g.xdo("mousemove", "--window", wid, cx + 25 * i, cy)
        time.sleep(0.1)
    g.xdo("mouseup", "1")
    s = wait(lambda s: s["camera"]["eye"] != eye0, "left-drag rotates the camera", 20)
    g.check(s["iteration"] == 0 and abs(s["sigma_c"] - radius) < 1e-9 * radius, "rotating picks nothing")
    # Double-click: the surface point under the cursor becomes the rotation centre.
    old = settled()
    dx, dy = press[0] - 20, press[1] + 15
    g.xdo("mousemove", "--window", wid, dx, dy)
    time.sleep(0.2)
    g.xdo("click", "--repeat", "2", "--delay", "80", "1")
    s = wait(lambda s: s["camera"]["target"] != old["camera"]["target"], "double-click sets the centre", 20)
    pt = project(old, s["camera"]["target"])
    g.check(abs(pt[0] - dx) < 0.5 and abs(pt[1] - dy) < 0.5,
            f"new centre is the surface point under the double-click ({pt[0]:.2f},{pt[1]:.2f} vs {dx},{dy})")
    g.check(norm(sub(s["camera"]["eye"], old["camera"]["eye"])) < 1e-9 * norm(old["camera"]["eye"]) + 1e-12,
            "the eye stays; the view turns to the new centre")
    g.xdo("key", "f")
    s = wait(lambda s: norm(sub(s["camera"]["target"], old["camera"]["target"])) < 1e-9, "F fits the view again", 20)
    d0 = norm(sub(s["camera"]["eye"], s["camera"]["target"]))
    g.xdo("mousemove", "--window", wid, cx, cy)
    g.xdo("click", "4")
    s = wait(lambda s: norm(sub(s["camera"]["eye"], s["camera"]["target"])) < d0 * 0.95, "wheel zooms in", 20)
    g.check(True, "wheel up moves the camera closer")

    # --- steps: Space x3, each changes the positions hash.
    hashes = [s["positions_hash"]]
    for k in range(1, 4):
        g.xdo("key", "space")
        s = wait(lambda s, k=k: s["iteration"] == k and not s["busy"], f"iteration {k}")
        hashes.append(s["positions_hash"])
    g.check(len(set(hashes)) == 4, f"every step changes positions_hash: {hashes}")
    g.check(s["unsaved"], "the stepped mesh counts as unsaved")

    g.xdo("key", "ctrl+z")
    s = wait(lambda s: s["iteration"] == 2, "Ctrl+Z -> iteration 2")
    g.check(s["positions_hash"] == hashes[2], "undo restores the exact positions of iteration 2")
    g.xdo("key", "ctrl+y")
    s = wait(lambda s: s["iteration"] == 3, "Ctrl+Y -> iteration 3")
    g.check(s["positions_hash"] == hashes[3], "redo restores the exact positions of iteration 3")
    g.xdo("key", "ctrl+z")
    s = wait(lambda s: s["iteration"] == 2, "Ctrl+Z again")

    g.xdo("key", "F12")
    s = wait(lambda s: s["last_screenshot"] != "", "F12 screenshot")
    path = s["last_screenshot"]
    g.check(os.path.dirname(path) == work and os.path.basename(path) == "bmd-screenshot-0001.png",
            f"F12 wrote {path}")
    g.check(path in s["status"], "the status line shows the saved path")
    w, h, bpp, rows = g.read_png(path)
    # Without the UI, "window" size is the 3D area as on screen, so the
    # image is framed exactly as the user sees it.
    views = [v for v in (s["view0"], s["view1"]) if v]
    area_w = sum(v["w"] for v in views) * s["window"]["fb_width"] / s["window"]["width"]
    area_h = views[0]["h"] * s["window"]["fb_height"] / s["window"]["height"]
    g.check((w, h) == (int(area_w), int(area_h)), f"screenshot has the 3D area's size {w}x{h} ({area_w}x{area_h})")
    g.xdo("key", "F12")
    s = wait(lambda s: s["last_screenshot"].endswith("0002.png"), "second F12 gets a new number")
    g.check(os.path.exists(os.path.join(work, "bmd-screenshot-0001.png")), "the first screenshot is kept")

    # --- unsaved changes: Ctrl+Q asks; Escape keeps working.
    g.xdo("key", "ctrl+q")
    s = wait(lambda s: s["dialog"] == "Unsaved changes", "Ctrl+Q with unsaved changes asks first", 20)
    g.check(proc.poll() is None, "... and does not quit yet")
    g.xdo("key", "Escape")
    s = wait(lambda s: s["dialog"] == "", "Escape cancels quitting", 20)
    g.check(proc.poll() is None, "still running after cancelling")

    # --- save: Ctrl+S proposes <stem>-it<N>.obj beside the mesh; Enter saves.
    g.xdo("key", "ctrl+s")
    s = wait(lambda s: s["dialog"] == "Save mesh", "Ctrl+S opens the save dialog", 20)
    target = os.path.join(work, f"fandisk-noisy-it{s['iteration']}.obj")
    g.check(s["save_path"] == target, f"proposed path {s['save_path']}")
    g.xdo("key", "Return")
    s = wait(lambda s: s["dialog"] == "" and not s["unsaved"], "Enter saves", 30)
    g.check(os.path.exists(target) and target in s["status"], f"saved {target}")
    saved_bytes = open(target, "rb").read()
    g.xdo("key", "space")
    s = wait(lambda s: s["iteration"] == 3 and not s["busy"] and s["unsaved"], "one more step, unsaved again")
    g.xdo("key", "ctrl+s")
    s = wait(lambda s: s["dialog"] == "Save mesh", "save dialog again", 20)
    g.check(s["save_path"] == os.path.join(work, "fandisk-noisy-it3.obj"), f"a new name per iteration: {s['save_path']}")
    time.sleep(0.3)
    g.xdo("key", "ctrl+a")  # the field has the keyboard: type the saved file's name over it
    g.xdo("type", "--delay", "20", target)
    s = wait(lambda s: s["save_path"] == target, "typed the existing file's name", 20)
    g.xdo("key", "Return")
    s = wait(lambda s: s["save_confirm_overwrite"], "an existing file: the dialog asks before replacing", 20)
    g.check(open(target, "rb").read() == saved_bytes, "the existing file is untouched while asking")
    g.xdo("key", "Escape")
    s = wait(lambda s: not s["save_confirm_overwrite"] and s["dialog"] == "Save mesh", "Escape: back from replacing", 20)
    g.xdo("key", "Escape")
    s = wait(lambda s: s["dialog"] == "", "Escape leaves the dialog", 20)
    g.check(open(target, "rb").read() == saved_bytes and s["unsaved"], "nothing was overwritten")
    g.xdo("key", "ctrl+z")
    s = wait(lambda s: s["iteration"] == 2 and not s["unsaved"], "undo back to the saved positions: nothing unsaved")

    # --- "Save first..." keeps the Quit that asked for it: Escape from the save
    # dialog drops it, a save carries it out.
    g.xdo("key", "space")
    s = wait(lambda s: s["iteration"] == 3 and not s["busy"] and s["unsaved"], "a step after the undo: unsaved again")
    g.xdo("key", "ctrl+q")
    s = wait(lambda s: s["dialog"] == "Unsaved changes", "Ctrl+Q asks again", 20)
    g.xdo("key", "ctrl+s")
    s = wait(lambda s: s["dialog"] == "Save mesh", "Ctrl+S in the question: save first", 20)
    g.xdo("key", "Escape")
    s = wait(lambda s: s["dialog"] == "" and "quit cancelled" in s["status"], "Escape from saving cancels the quit", 20)
    g.check(proc.poll() is None and s["unsaved"], "... and the viewer stays, still unsaved")
    g.xdo("key", "ctrl+q")
    s = wait(lambda s: s["dialog"] == "Unsaved changes", "Ctrl+Q asks once more", 20)
    g.xdo("key", "ctrl+s")
    s = wait(lambda s: s["dialog"] == "Save mesh", "save first again", 20)
    target3 = s["save_path"]  # a new name (iteration 3) in the folder last saved to
    g.check(target3 == os.path.join(work, "fandisk-noisy-it3.obj"), f"proposed {target3}")
    g.xdo("key", "Return")
    t0 = time.time()
    while proc.poll() is None and time.time() - t0 < 20:
        time.sleep(0.1)
    g.check(proc.returncode == 0, f"after the save the viewer quits, as asked, with exit code 0 (got {proc.returncode})")
    g.check(os.path.exists(target3) and open(target3, "rb").read() != saved_bytes, "the save wrote iteration 3")


if __name__ == "__main__":
    g.main_wrapper(main)
