"""Suggest around the pick, as a person uses it: on the Stanford bunny
(35,947 vertices, above the 10,000 a region holds) pick a vertex, tick
"Suggest around the pick", press Suggest: the search runs on one patch
grown from the picked vertex and puts its choice into pane B."""
import os
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def main():
    a = g.parse_args(["--bunny"])
    work = os.path.join(a.workdir, "suggest_around")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    dump = os.path.join(work, "state.json")
    proc = subprocess.Popen([a.studio, a.bunny, "--pick", "100", "--radius", "0.003", "--dump-state", dump,
                             "--no-confirm"], cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env={**os.environ, "XDG_CONFIG_HOME": work})

    def wait(pred, what, timeout=120):
        return g.wait_dump(dump, pred, timeout, what, proc)

    try:
        s = wait(lambda s: s["frame_ready"] and "suggest_around_pick" in s["widgets"] and "suggest" in s["widgets"],
                 "the panel offers Suggest around the pick")
        wid = g.find_window(proc.pid)
        g.click_widget(wid, s, "suggest_around_pick")
        s = wait(lambda s: s["suggest_around_pick"], "the box is ticked")
        g.click_widget(wid, s, "suggest")
        s = wait(lambda s: s["suggested"] != "" and not s["busy"], "Suggest returns a choice", 240)
        g.check(s["suggested_around"] == 100, f"the search grew its patch from the picked vertex ({s['suggested_around']})")
        g.check(0 < s["suggested_sample"] <= 10000, f"on one patch of the mesh ({s['suggested_sample']} vertices)")
        method = s["suggested"].split()[0]
        g.check(s["active_pane"] == "B" and s["pane_b"]["method"] == method,
                f"pane B runs the suggested method {method}: {s['pane_b']['summary']}")
    finally:
        if proc.poll() is None:
            proc.kill()
        print("--- bmd-studio output ---\n" + (proc.communicate()[0] or "")[-1500:])


g.main_wrapper(main)
