"""The self-intersection overlay as a person uses it: after steps that make
the Fandisk's sides cross, the crossing faces get marks of fixed size on
screen, and View's "Show next crossing" frames one crossing face after
another (the status says which), on the pane the overlay shows."""
import os
import sys
import time

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def main():
    a = g.parse_args()
    noisy = os.path.join(os.path.dirname(a.mesh), "..", "core", "tests", "data", "benchmark", "Fandisk0.3",
                         "Noisy.obj")
    proc, dump = g.open_studio(a.studio, os.path.normpath(noisy), os.path.join(a.workdir, "crossings"), "--tab",
                               "view", "--overlay", "self-intersections", "--b-options",
                               "sigma-c-edges=2,sigma-s-edges=1", "--iterations", "20")

    def wait(pred, what, timeout=180):
        return g.wait_dump(dump, pred, timeout, what, proc)

    try:
        s = wait(lambda s: s["frame_ready"] and s["pane_b"]["iteration"] == 20 and not s["busy"] and s["judged"]
                 and s["self_intersections"] > 0, "20 steps, judged, with crossings")
        faces = wait(lambda s: s["crossing_marks_b"] > 0, "crossing faces marked")["crossing_marks_b"]
        g.check(faces >= s["self_intersections"] ** 0.5, f"{faces} faces marked for {s['self_intersections']} pairs")
        wid = g.find_window(proc.pid)
        s = wait(lambda s: "next_crossing" in s["widgets"], "the View tab shows the button")
        target0 = s["camera"]["target"]
        crossings = s["self_intersections"]
        g.click_widget(wid, s, "next_crossing")
        s = wait(lambda s: s["status"].startswith("Crossing face 1 of "), "the first crossing face is framed")
        g.check(s["status"].endswith(")") and "on pane B" in s["status"], f"the status names it: {s['status']}")
        g.check(s["camera"]["target"] != target0, "the camera moved to it")
        first_target = s["camera"]["target"]
        time.sleep(0.2)
        g.click_widget(wid, s, "next_crossing")
        s = wait(lambda s: s["status"].startswith("Crossing face 2 of "), "the next one")
        g.check(s["camera"]["target"] != first_target, "and the camera moved again")
        print(f"ok: {crossings} crossing pairs; {s['status']}")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-1500:])


g.main_wrapper(main)
