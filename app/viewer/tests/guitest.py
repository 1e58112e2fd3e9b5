"""Shared helpers of the bmd-studio GUI tests: PNG decoding (stdlib only),
polling the --dump-state file, and driving the real window with xdotool."""
import argparse
import json
import os
import struct
import subprocess
import sys
import time
import zlib


def parse_args(extra=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--studio", required=True)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--workdir", required=True)
    for a in extra or []:
        ap.add_argument(a, default="")
    return ap.parse_args()


class Fail(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Fail(msg)
    print("ok:", msg, flush=True)


def read_png(path):
    """Returns (width, height, rows) with rows[y] a bytes object of RGBA (or RGB) pixels."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise Fail(f"{path}: not a PNG")
    pos, idat, w = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise Fail(f"{path}: unsupported PNG format depth={depth} type={ctype}")
            bpp = 4 if ctype == 6 else 3
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        ft = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ft == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ft == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif ft == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ft == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def open_studio(studio, mesh, work, *extra):
    """A fresh work folder and bmd-studio on `mesh` in it, writing its state
    to work/state.json (settings kept in the folder too); returns (proc, dump)."""
    import shutil
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    dump = os.path.join(work, "state.json")
    proc = subprocess.Popen([studio, mesh, "--dump-state", dump, "--no-confirm", *extra], cwd=work,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "XDG_CONFIG_HOME": work})
    return proc, dump


def click_widget(wid, state, name):
    """Moves to the centre of a dumped widget and clicks (a frame in between:
    ImGui sees the hover in one frame, the press in the next)."""
    r = state["widgets"][name]
    xdo("mousemove", "--window", wid, int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2))
    time.sleep(0.15)
    xdo("click", "1")


def start_ctrl_drag(wid, state, steps, dx=4):
    """Presses Ctrl and the left button at the centre of the first view, then
    moves `steps` times by dx px to the right, button still down (a pick's
    drag); returns the centre (x, y). The caller releases."""
    r = state["view0"]
    x, y = int(r["x"] + r["w"] / 2), int(r["y"] + r["h"] / 2)
    xdo("mousemove", "--window", wid, x, y)
    time.sleep(0.1)
    xdo("keydown", "ctrl")
    xdo("mousedown", "1")
    for k in range(1, steps + 1):
        xdo("mousemove", "--window", wid, x + dx * k, y)
        time.sleep(0.03)
    return x, y


def run_studio(args, cwd, timeout=120):
    p = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def read_dump(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def wait_dump(path, pred, timeout, what, proc=None):
    """Polls the dump file until pred(state) holds; returns the state."""
    t0 = time.time()
    last = None
    while time.time() - t0 < timeout:
        s = read_dump(path)
        if s is not None:
            last = s
            try:
                if pred(s):
                    return s
            except (KeyError, TypeError):
                pass
        if proc is not None and proc.poll() is not None:
            raise Fail(f"bmd-studio exited (code {proc.returncode}) while waiting for: {what}")
        time.sleep(0.1)
    raise Fail(f"timeout waiting for: {what}; last state: {json.dumps(last)[:600] if last else None}")


def xdo(*args):
    r = subprocess.run(["xdotool", *map(str, args)], capture_output=True, text=True, timeout=30)
    if r.returncode != 0:
        raise Fail(f"xdotool {' '.join(map(str, args))} failed: {r.stderr.strip()}")
    return r.stdout.strip()


def find_window(pid=None, timeout=30):
    """The bmd-studio window (of process pid, when given: GLFW sets _NET_WM_PID)."""
    t0 = time.time()
    by_pid = ["--pid", str(pid)] if pid else []
    while time.time() - t0 < timeout:
        r = subprocess.run(["xdotool", "search", "--sync", "--onlyvisible", *by_pid, "--name", "bmd-studio"],
                           capture_output=True, text=True, timeout=timeout)
        ids = r.stdout.split()
        if ids:
            return ids[0]
        time.sleep(0.2)
    raise Fail("bmd-studio window not found")


def main_wrapper(fn):
    try:
        fn()
    except Fail as e:
        print("FAIL:", e, flush=True)
        sys.exit(1)
    print("PASS", flush=True)
