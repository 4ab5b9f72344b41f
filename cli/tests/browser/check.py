#!/usr/bin/env python3
"""Opens an `mgp view` page in headless Chromium and checks what a person would see.

    check.py PAGE.html NAME --markers N [--task K] [--closed] [--out DIR] [--expect-fail]

Takes screenshots at the path's start, middle and end (the page's #step=0|mid|end), reads the
DOM once the page has run (--dump-dom), and asserts:
  - the page started (body data-ready) and reported no error: nothing in <pre id="errors">
    (the page collects window errors, rejections and console.error there) and no "Uncaught"
    in Chromium's console log;
  - the 3D view is not blank: the area between the panels has many distinct colours and
    real contrast;
  - the robot is drawn (its orange link colour covers a few hundred pixels) and moves: its
    pixels differ between start and middle, and between start and end unless the path
    returns to where it began (--closed: a multi-goal tour ends at home);
  - the pose markers are there: the page made N of them (data-pose-markers) and, for N > 0,
    the start screenshot shows the not-yet-visited markers' yellow.
Screenshots go to DIR (default target/view-screenshots). Standard library only (PNG decoding
with zlib). With --expect-fail the exit status is inverted: a deliberately broken page must
fail the checks (the script's own test). Exit status 0 on success.
"""

import argparse
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

WIDTH, HEIGHT = 1280, 800
# The 3D area the panels leave free in a 1280x800 window (x0, y0, x1, y1).
FREE = (0, 170, 950, 680)
ORANGE = (255, 138, 31)  # the links' colour (view.js linkMat), lit: hue kept, value varies
YELLOW = (255, 210, 74)  # a pose marker not yet visited


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check.py: no chromium on PATH (apt-get install chromium)")


def run_chromium(args, url):
    cmd = [
        chromium(), "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader", "--hide-scrollbars", "--mute-audio",
        "--no-first-run", "--disable-extensions", "--enable-logging=stderr", "--v=0",
        f"--window-size={WIDTH},{HEIGHT}", "--virtual-time-budget=5000",
    ] + args + [url]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    return p.stdout, p.stderr


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, f"{path}: unsupported PNG"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return w, h, rows


def region(rows, box):
    x0, y0, x1, y1 = box
    return [(x, y, rows[y][x]) for y in range(y0, min(y1, len(rows))) for x in range(x0, min(x1, len(rows[0])))]


def is_orange(c):
    r, g, b = c
    return r > 120 and b < 0.35 * r and 0.35 * r < g < 0.75 * r


def near(c, ref, tol=40):
    return all(abs(a - b) <= tol for a, b in zip(c, ref))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("name")
    ap.add_argument("--markers", type=int, required=True)
    ap.add_argument("--task", type=int, default=1)
    ap.add_argument("--out", default="target/view-screenshots")
    ap.add_argument("--closed", action="store_true", help="the path ends where it starts")
    ap.add_argument("--expect-fail", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    url = "file://" + os.path.abspath(a.page) + f"#task={a.task}&step="
    failures = []

    def check(ok, what):
        print(f"  {'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            failures.append(what)

    print(f"{a.name}: {a.page}")
    dom, log = run_chromium(["--dump-dom"], url + "end")
    # The last one: the element itself, after the page's scripts.
    found = re.findall(r'<pre id="errors"[^>]*>(.*?)</pre>', dom, re.S)
    errors = found[-1] if found else None
    body = re.search(r"<body([^>]*)>", dom)
    attrs = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(1))) if body else {}
    check(attrs.get("ready") == "1", f"the viewer started (data-ready={attrs.get('ready')})")
    text = errors.strip() if errors is not None else "<no errors element>"
    check(errors is not None and text == "", f"no errors in the page ({text[:200] or 'none'})")
    uncaught = [l for l in log.splitlines() if "Uncaught" in l]
    check(not uncaught, f"no uncaught exception in the console log ({uncaught[:1]})")
    check(attrs.get("pose-markers") == str(a.markers),
          f"{a.markers} pose markers (data-pose-markers={attrs.get('pose-markers')})")

    shots = {}
    for s in ("0", "mid", "end"):
        png = os.path.join(a.out, f"{a.name}-{'start' if s == '0' else s}.png")
        if os.path.exists(png):
            os.remove(png)
        run_chromium([f"--screenshot={png}"], url + s)
        if not os.path.exists(png):
            check(False, f"screenshot {png} written")
            continue
        shots[s] = read_png(png)[2]
        print(f"  wrote {png}")
    if len(shots) < 3:
        return finish(a, failures)

    free = {s: region(rows, FREE) for s, rows in shots.items()}
    colours = {c for _, _, c in free["0"]}
    lum = [0.3 * r + 0.59 * g + 0.11 * b for _, _, (r, g, b) in free["0"]]
    spread = sorted(lum)[int(0.99 * len(lum))] - sorted(lum)[int(0.01 * len(lum))]
    check(len(colours) > 200 and spread > 60,
          f"the 3D view is not blank ({len(colours)} colours, luminance spread {spread:.0f})")
    robot = {s: {(x, y) for x, y, c in f if is_orange(c)} for s, f in free.items()}
    for s in robot:
        check(len(robot[s]) > 300, f"the robot is drawn at step {s} ({len(robot[s])} orange pixels)")

    def moved(s, t):
        union = robot[s] | robot[t]
        return len(robot[s] ^ robot[t]) / max(1, len(union))

    check(moved("0", "mid") > 0.2, f"the robot moves from the start to the middle ({moved('0', 'mid'):.2f} of its pixels)")
    if a.closed:
        print(f"  info: a closed tour, start and end alike ({moved('0', 'end'):.2f} of the pixels differ)")
    else:
        check(moved("0", "end") > 0.2, f"the robot moves from the start to the end ({moved('0', 'end'):.2f} of its pixels)")
    if a.markers > 0:
        yellow = sum(1 for _, _, c in free["0"] if near(c, YELLOW))
        check(yellow > 20, f"unvisited pose markers visible at the start ({yellow} yellow pixels)")
    return finish(a, failures)


def finish(a, failures):
    if a.expect_fail:
        if failures:
            print(f"{a.name}: failed as it must ({len(failures)} checks)")
            return 0
        print(f"{a.name}: a broken page PASSED the checks")
        return 1
    print(f"{a.name}: {'FAILED' if failures else 'passed'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
