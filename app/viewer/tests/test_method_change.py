"""Changing the method of a pane that has steps asks first, as a person
sees it: Restart goes back to the mesh as loaded (undoable), Continue (or
Enter) keeps the result, Esc keeps everything as it was."""
import os
import sys
import time

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def main():
    a = g.parse_args()
    proc, dump = g.open_studio(a.studio, a.mesh, os.path.join(a.workdir, "method_change"))

    def wait(pred, what, timeout=120):
        return g.wait_dump(dump, pred, timeout, what, proc)

    def click(name, s):
        g.click_widget(wid, s, name)

    def pick(method):
        s = wait(lambda s: "method_combo" in s["widgets"] and s["widgets"]["method_combo"]["h"] > 0,
                 "the chooser is drawn (closed)")
        click("method_combo", s)
        key = "method_item_" + method
        wait(lambda s: key in s["widgets"], "the chooser opens")
        settle_and_click(key)

    def settle_and_click(key):
        # ImGui places a popup in its second frame, and the viewer draws a
        # frame only on input: nudge the pointer until the widget stays put.
        last = None
        for i in range(20):
            g.xdo("mousemove_relative", "--", 1 if i % 2 == 0 else -1, 0)
            time.sleep(0.1)
            r = (g.read_dump(dump) or {}).get("widgets", {}).get(key)
            if r is not None and r == last:
                break
            last = r
        click(key, g.read_dump(dump))

    def step(it):
        r = s["view0"]
        g.xdo("mousemove", "--window", wid, int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2))
        g.xdo("key", "--window", wid, "space")
        return wait(lambda s: not s["busy"] and s["pane_b"]["iteration"] == it, f"step to iteration {it}")

    try:
        s = wait(lambda s: s["frame_ready"] and "method_combo" in s["widgets"], "the window shows the panel")
        wid = g.find_window(proc.pid)
        s = step(1)
        pick("taubin")
        s = wait(lambda s: s["dialog"] == "Change method", "a change on a stepped pane asks first")
        g.check(s["pane_b"]["method"] == "bilateral", "nothing changed yet")
        wait(lambda s: "method_restart" in s["widgets"], "the question's buttons are drawn")
        settle_and_click("method_restart")
        s = wait(lambda s: s["dialog"] == "", "Restart closes the question")
        g.check(s["pane_b"]["method"] == "taubin" and s["pane_b"]["iteration"] == 0,
                f"Restart: taubin from the mesh as loaded ({s['pane_b']})")
        g.check(s["undo_depth"] >= 1, "the restart is undoable")
        s = step(1)
        pick("implicit")
        wait(lambda s: s["dialog"] == "Change method", "asked again")
        g.xdo("key", "Escape")
        s = wait(lambda s: s["dialog"] == "", "Esc cancels")
        g.check(s["pane_b"]["method"] == "taubin" and s["pane_b"]["iteration"] == 1, "Esc keeps method and result")
        pick("implicit")
        wait(lambda s: s["dialog"] == "Change method", "asked once more")
        g.xdo("key", "Return")
        s = wait(lambda s: s["dialog"] == "", "Enter continues")
        g.check(s["pane_b"]["method"] == "implicit" and s["pane_b"]["iteration"] == 1,
                f"Continue: implicit from the result ({s['pane_b']})")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-1500:])


g.main_wrapper(main)
