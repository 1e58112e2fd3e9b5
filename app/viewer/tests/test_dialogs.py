"""The open and save dialogs as a person uses them: keys and clicks through
xdotool, state read from --dump-state.
- Open: the path field has the keyboard at once; a typed folder + Enter
  enters it (no "no file extension"); the browser follows the typed path;
  a typed file + Enter opens it.
- Help: Esc closes the open menu.
- Save: proposes "<stem>-itN.ext"; a failed save offers its path again;
  after saving into another folder, the next Save proposes that folder; the
  unsaved question names the last save.
- Copy as command: the dumped command, run with the real bmd, gives the
  file the viewer saved, byte for byte."""
import json
import os
import shutil
import subprocess
import sys
import time

sys.dont_write_bytecode = True
import guitest as g  # noqa: E402


def main():
    a = g.parse_args(["--bmd"])
    work = os.path.join(a.workdir, "dialogs")
    shutil.rmtree(work, ignore_errors=True)
    sub = os.path.join(work, "meshes")
    outdir = os.path.join(work, "results")
    os.makedirs(sub)
    os.makedirs(outdir)
    shutil.copy(a.mesh, os.path.join(sub, "second.obj"))
    dump = os.path.join(work, "state.json")
    proc = subprocess.Popen([a.studio, a.mesh, "--dump-state", dump, "--window", "1280x800"], cwd=work,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "XDG_CONFIG_HOME": work})

    def wait(pred, what, timeout=60):
        return g.wait_dump(dump, pred, timeout, what, proc)

    def typ(text):
        g.xdo("type", "--delay", "20", text)

    try:
        s = wait(lambda s: s["vertices"] > 0 and not s["busy"] and s["frame_ready"], "mesh loaded")
        wid = g.find_window(proc.pid)
        # --- Help: Esc closes the menu (it stayed open and blocked the hovers under it).
        s = wait(lambda s: "menu_help" in s["widgets"], "the menu bar is drawn")
        r = s["widgets"]["menu_help"]
        g.xdo("mousemove", "--window", wid, int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2))
        time.sleep(0.15)
        g.xdo("click", "1")
        wait(lambda s: s["menu_open"], "the Help menu opens")
        g.xdo("mousemove", "--window", wid, 800, 400)
        g.xdo("key", "Escape")
        wait(lambda s: not s["menu_open"], "Esc closes the Help menu")
        g.xdo("mousemove", "--window", wid, 800, 400)
        # --- Open: typing goes to the path field at once; a folder + Enter enters it.
        g.xdo("key", "ctrl+o")
        wait(lambda s: s["dialog"] == "Open mesh", "open dialog")
        time.sleep(0.3)
        typ(sub)
        s = wait(lambda s: s["open_path"] == sub, "typed path in the field (it had the keyboard)")
        g.check(os.path.samefile(s["browse_dir"], sub), f"the browser follows the typed folder: {s['browse_dir']}")
        g.xdo("key", "Return")
        s = wait(lambda s: s["open_path"].rstrip("/") == sub and s["open_path"].endswith("/"), "Enter on a folder")
        g.check(s["dialog"] == "Open mesh", "Enter on a folder keeps the dialog open (it enters the folder)")
        g.check("extension" not in s["status"], f"no 'no file extension' error: {s['status']}")
        typ("second.obj")
        g.xdo("key", "Return")
        s = wait(lambda s: s["mesh_path"].endswith("second.obj") and not s["busy"], "typed file + Enter opens it")

        # --- Save: the proposal, then a save into another folder.
        g.xdo("key", "space")
        s = wait(lambda s: s["iteration"] == 1 and not s["busy"], "one step")
        g.xdo("key", "ctrl+s")
        s = wait(lambda s: s["dialog"] == "Save mesh", "save dialog")
        g.check(os.path.basename(s["save_path"]) == "second-it1.obj", f"proposes second-it1.obj: {s['save_path']}")
        g.check(os.path.dirname(s["save_path"]) == sub, "in the input's folder (writable)")
        # A failed save keeps the typed path for the next try.
        time.sleep(0.3)
        g.xdo("key", "ctrl+a")
        bad = os.path.join(work, "no-such-folder", "x.ply")
        typ(bad)
        wait(lambda s: s["save_path"] == bad, "typed a path in a missing folder")
        g.xdo("key", "Return")
        wait(lambda s: s["dialog"] == "Error", "the save fails with an error")
        g.xdo("key", "Escape")
        wait(lambda s: s["dialog"] == "", "error closed")
        g.xdo("key", "ctrl+s")
        s = wait(lambda s: s["dialog"] == "Save mesh", "save dialog again")
        g.check(s["save_path"] == bad, f"the failed path is offered again: {s['save_path']}")
        time.sleep(0.3)
        # One BackSpace at a time until the field is empty: ImGui drops keys
        # that come faster than its frames, and a loaded machine draws slower
        # (four times the keys were not enough while other tests ran), so
        # keys go on until the field is empty, within a time bound; more on
        # an empty field change nothing.
        deadline = time.time() + 90
        while time.time() < deadline:
            cur = g.read_dump(dump)
            if cur and cur["save_path"] == "":
                break
            g.xdo("key", "BackSpace")
            time.sleep(0.05)
        wait(lambda s: s["save_path"] == "", "the field emptied")
        target = os.path.join(outdir, "first.ply")
        typ(target)
        s = wait(lambda s: s["save_path"] == target, "typed save path")
        g.check(os.path.samefile(s["save_browse_dir"], outdir), "the save browser follows the typed folder")
        g.xdo("key", "Return")
        s = wait(lambda s: s["dialog"] == "" and not s["unsaved"], "saved")
        g.check(os.path.exists(target), "the file was written")
        command = s["command"]
        g.check(" denoise " in command and "--iterations 1" in command, f"command: {command}")
        g.xdo("key", "space")
        s = wait(lambda s: s["iteration"] == 2 and not s["busy"], "second step")
        g.xdo("key", "ctrl+s")
        s = wait(lambda s: s["dialog"] == "Save mesh", "save dialog again")
        g.check(os.path.dirname(s["save_path"]) == outdir, f"Save proposes the last folder saved to: {s['save_path']}")
        g.xdo("key", "Escape")
        wait(lambda s: s["dialog"] == "", "save cancelled")
        g.xdo("key", "ctrl+q")
        s = wait(lambda s: s["dialog"] == "Unsaved changes", "unsaved question")
        g.check(s["saved_iteration"] == 1, "the document knows the last save holds iteration 1")
        g.xdo("key", "Escape")
        wait(lambda s: s["dialog"] == "", "question cancelled")
        g.check(proc.poll() is None, "still running after Cancel")
    finally:
        if proc.poll() is None:
            proc.kill()
        out = proc.communicate()[0] or ""
        print("--- bmd-studio output ---\n" + out[-2000:])

    # The copied command, run for real, gives the file the viewer saved at iteration 1.
    if not a.bmd:
        print("note: bmd not built; command check skipped")
        return
    cli_out = os.path.join(work, "cli.ply")
    # bmd is not on this test's PATH: the command calls the one beside the viewer.
    prog = command.split(" denoise ")[0].strip("'")
    g.check(prog == "bmd" or os.path.samefile(prog, a.bmd), f"the command calls a bmd that is there: {prog}")
    cmd = command.replace(" -o second-it1.ply", " -o " + cli_out)
    r = subprocess.run(cmd, shell=True, cwd=work, capture_output=True, text=True, timeout=120)
    g.check(r.returncode == 0, f"the command runs: {cmd}\n{r.stderr}")
    r = subprocess.run([a.bmd, "metrics", cli_out, "--reference", target, "--json"], capture_output=True, text=True,
                       timeout=60)
    g.check(r.returncode == 0, f"bmd metrics runs: {r.stderr}")
    m = json.loads(r.stdout)
    g.check(m["mean_vertex_distance"] == 0 and m["theta_deg"] == 0,
            f"the command's mesh equals the viewer's saved mesh exactly: {m}")


if __name__ == "__main__":
    g.main_wrapper(main)
