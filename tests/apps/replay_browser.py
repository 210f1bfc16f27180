#!/usr/bin/env python3
"""The replay page in a real browser.

Headless Chromium loads replay.html pages written by `mnav run` and this
test checks, against trajectories.csv (not the page's own code):
  * no console errors and no error marker (window.onerror) in the DOM;
  * screenshots at t = 0 and at the end show every robot, in its status
    colour, where trajectories.csv puts it (the page's documented view
    transform, with the view set by the URL), and nothing robot-coloured
    where the robots are not;
  * autoplay advances the clock (virtual time);
  * following a robot draws its laser rays ahead of it (pixels along its
    heading change, pixels behind it do not) and, for DeepMNavigate, its
    map (the cells of its own disc tinted red).

Usage: replay_browser.py MNAV WORKDIR. Chromium missing is a failure with
a clear message (./dev setup installs it), unless MNAV_SKIP_BROWSER_TESTS=1,
which skips (exit 77).
"""
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import zlib

import numpy as np

SKIP = 77
W = H = 800
MARGIN = 20  # the page's fit margin, px
# Robot fill colours by status (replay_template.html).
COLOURS = {"active": (242, 140, 13), "arrived": (38, 166, 64), "collided": (217, 13, 13), "stuck": (128, 128, 128)}

SCENARIO = """name: replay-test
dt: 0.1
time_limit: 30
goal_tolerance: 0.1
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
agents:
  - {start: [2.0, 0.0, 3.14159265], goal: [-2.0, 0.0]}
  - {start: [-2.0, 0.05, 0.0], goal: [2.0, 0.05]}
  - {start: [0.0, 2.0, -1.5707963], goal: [0.0, -2.0]}
  - {start: [0.05, -2.0, 1.5707963], goal: [0.05, 2.0]}
obstacles:
  - [[1.0, 1.0], [1.5, 1.0], [1.5, 1.5], [1.0, 1.5]]
policy: {type: orca}
"""

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL:", msg)


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=180, **kw)
    if r.returncode != 0:
        print("command failed:", " ".join(cmd), "\n", r.stdout, r.stderr)
        sys.exit(1)
    return r


CHROME_FLAGS = ["--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", "--enable-logging=stderr",
                "--v=0", "--force-device-scale-factor=1", f"--window-size={W},{H}"]


def console_errors(stderr):
    # Chromium logs page console messages as INFO:CONSOLE lines.
    return [l for l in stderr.splitlines() if ":CONSOLE" in l]


def chrome(chromium, url, extra):
    r = subprocess.run([chromium] + CHROME_FLAGS + extra + [url], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, f"chromium exited {r.returncode} on {url}: {r.stderr[-500:]}")
    errs = console_errors(r.stderr)
    check(not errs, f"console messages on {url}: {errs}")
    return r


def screenshot(chromium, page, frag, out):
    if os.path.exists(out):
        os.remove(out)
    chrome(chromium, "file://" + page + "#" + frag, [f"--screenshot={out}", "--virtual-time-budget=2000"])
    check(os.path.exists(out), f"no screenshot {out}")
    return read_png(out)


def dump_dom(chromium, page, frag, budget=2000):
    r = chrome(chromium, "file://" + page + "#" + frag, ["--dump-dom", f"--virtual-time-budget={budget}"])
    dom = r.stdout
    check('data-state="ready"' in dom, f"page not ready ({frag}): {dom[:300]}")
    check(re.search(r"<body[^>]*data-error", dom) is None and 'id="mnav-error"' not in dom,
          f"error marker in the DOM ({frag})")
    return dom


def read_png(path):
    """RGB array (H x W x 3) of an 8-bit, non-interlaced PNG (what Chromium writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            depth, ctype, interlace = body[8], body[9], body[12]
            assert depth == 8 and ctype in (2, 6) and interlace == 0, "unsupported PNG"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8)
    stride = w * bpp
    img = np.zeros((h, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for r in range(h):
        f = raw[r * (stride + 1)]
        line = raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 1:  # Sub: running sums per channel
            cur = np.cumsum(line.reshape(w, bpp), axis=0).reshape(-1) % 256
        elif f == 2:
            cur = (line + prev) % 256
        else:
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                if f == 3:
                    cur[x] = (line[x] + (a + b) // 2) % 256
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    cur[x] = (line[x] + pr) % 256
        img[r] = cur
        prev = cur
    return img.reshape(h, w, bpp)[:, :, :3]


def load_csv(path):
    rows = list(csv.DictReader(open(path)))
    ts = sorted({float(r["t"]) for r in rows})
    n = max(int(r["agent"]) for r in rows) + 1
    by = {}
    for r in rows:
        by[(float(r["t"]), int(r["agent"]))] = (float(r["x"]), float(r["y"]), float(r["theta"]), r["status"])
    return ts, n, by


class View:
    """The page's documented transform for #view=x0,y0,x1,y1 on a w x h window."""

    def __init__(self, x0, y0, x1, y1, w=W, h=H):
        self.b = (x0, y0, x1, y1)
        self.w, self.h = w, h
        self.s = min((w - 2 * MARGIN) / (x1 - x0), (h - 2 * MARGIN) / (y1 - y0))
        self.cx, self.cy = (x0 + x1) / 2, (y0 + y1) / 2

    def px(self, x, y):
        return self.w / 2 + (x - self.cx) * self.s, self.h / 2 - (y - self.cy) * self.s

    def frag(self):
        return "view=" + ",".join(f"{v:.6f}" for v in self.b)


def pixel(img, x, y):
    r, c = int(round(y)), int(round(x))
    if not (0 <= r < img.shape[0] and 0 <= c < img.shape[1]):
        check(False, f"pixel ({x:.1f}, {y:.1f}) outside the screenshot")
        return np.zeros(3, dtype=np.int32)
    return img[r, c]


def is_colour(p, c, tol=24):
    return all(abs(int(p[k]) - c[k]) <= tol for k in range(3))


def robot_colour(p):
    return any(is_colour(p, c) for c in COLOURS.values())


def check_robots(img, view, by, t, n, radius, label):
    for i in range(n):
        x, y, th, status = by[(t, i)]
        # Half a radius behind the centre: inside the disc, off its heading line.
        px, py = view.px(x - 0.5 * radius * math.cos(th), y - 0.5 * radius * math.sin(th))
        p = pixel(img, px, py)
        check(is_colour(p, COLOURS[status]),
              f"{label}: robot {i} ({status}) at ({x:.3f}, {y:.3f}) -> pixel ({px:.1f}, {py:.1f}) is {tuple(p)}, "
              f"expected {COLOURS[status]}")


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    mnav, work = sys.argv[1], os.path.abspath(sys.argv[2])
    chromium = find_chromium()
    if not chromium:
        # Skipped only on request: a machine without a browser (a headless
        # build box that does not run ./dev setup) may opt out explicitly;
        # otherwise a missing chromium fails, so CI cannot pass silently.
        if os.environ.get("MNAV_SKIP_BROWSER_TESTS") == "1":
            print("skipped: chromium not found and MNAV_SKIP_BROWSER_TESTS=1")
            return SKIP
        print("FAIL: chromium not found on PATH; install it (./dev setup, or apt-get install chromium), "
              "or set MNAV_SKIP_BROWSER_TESTS=1 to skip this test")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scen = os.path.join(work, "replay-test.yaml")
    open(scen, "w").write(SCENARIO)
    out = os.path.join(work, "orca")
    run([mnav, "run", scen, "--out", out, "--record-observations"])
    page = os.path.join(out, "replay.html")
    ts, n, by = load_csv(os.path.join(out, "trajectories.csv"))
    radius = 0.12
    # The view: every recorded position, 1.2 m round (chosen here, not by the page).
    xs = [v[0] for v in by.values()]
    ys = [v[1] for v in by.values()]
    view = View(min(xs) - 1.2, min(ys) - 1.2, max(xs) + 1.2, max(ys) + 1.2)
    check(radius * view.s > 8, f"robots too small for pixel checks ({radius * view.s:.1f} px)")
    base = view.frag() + "&hud=0&trail=0"

    # Loads cleanly; the clock starts at 0.
    dom = dump_dom(chromium, page, base)
    m = re.search(r'id="clock" data-t="([0-9.]+)"', dom)
    check(m is not None and float(m.group(1)) == 0.0, "clock not at 0 without autoplay")

    # t = 0 and the end.
    first, last = ts[0], ts[-1]
    img0 = screenshot(chromium, page, base + "&k=0", os.path.join(work, "t0.png"))
    check(img0.shape[:2] == (H, W), f"screenshot is {img0.shape[1]} x {img0.shape[0]}, not {W} x {H}")
    check_robots(img0, view, by, first, n, radius, "t=0")
    img1 = screenshot(chromium, page, base + "&t=end", os.path.join(work, "end.png"))
    check_robots(img1, view, by, last, n, radius, "t=end")
    # Nothing robot-coloured where no robot is: at t = 0 the end positions,
    # at the end the start positions (when far enough from every robot then).
    for img, t_here, t_other, label in ((img0, first, last, "t=0"), (img1, last, first, "t=end")):
        for i in range(n):
            x, y = by[(t_other, i)][:2]
            if min(math.hypot(x - by[(t_here, j)][0], y - by[(t_here, j)][1]) for j in range(n)) < 4 * radius:
                continue
            p = pixel(img, *view.px(x, y))
            check(not robot_colour(p), f"{label}: robot colour {tuple(p)} at ({x:.2f}, {y:.2f}) where no robot is")
    # The obstacle is drawn (blue) where the scenario has it.
    p = pixel(img0, *view.px(1.25, 1.25))
    check(is_colour(p, (51, 102, 217)), f"obstacle pixel is {tuple(p)}")

    # Play advances the clock: 3 s of virtual time at speed 1.
    dom = dump_dom(chromium, page, base + "&autoplay=1", budget=3000)
    m = re.search(r'id="clock" data-t="([0-9.]+)"', dom)
    check(m is not None and 1.0 <= float(m.group(1)) <= min(last, 4.0),
          f"autoplay: clock {m.group(1) if m else None} after 3 s of virtual time")

    # Following robot 0 at t = 0 draws its rays: pixels along its heading
    # (ahead of the disc, within the laser's 4 m and before it meets
    # anything) change; behind it (outside the 180 deg field) they do not.
    img_f = screenshot(chromium, page, base + "&k=0&follow=0&track=0", os.path.join(work, "follow.png"))
    x, y, th, _ = by[(first, 0)]
    ahead = changed = 0
    for k in range(10):
        d = 2 * radius + k * 0.1
        q = view.px(x + d * math.cos(th), y + d * math.sin(th))
        ahead += 1
        changed += int(np.any(np.abs(pixel(img_f, *q) - pixel(img0, *q)) > 20))
    check(changed >= 8, f"follow: only {changed}/{ahead} pixels along robot 0's heading changed")
    for d in (0.6, 0.8, 1.0):
        q = view.px(x - d * math.cos(th), y - d * math.sin(th))
        check(np.all(np.abs(pixel(img_f, *q) - pixel(img0, *q)) <= 20), f"follow: pixel {d} m behind robot 0 changed")
    dom = dump_dom(chromium, page, base + "&k=0&follow=0&track=0&hud=1")
    check('data-agent="0"' in dom and "laser: 512 beams" in dom, "follow panel does not show robot 0's laser")

    # DeepMNavigate: the followed robot's map is drawn over the floor.
    dm = os.path.join(work, "deepmnavigate")
    run([mnav, "run", scen, "--policy", "deepmnavigate", "--out", dm, "--record-observations"])
    dpage = os.path.join(dm, "replay.html")
    dts, _, dby = load_csv(os.path.join(dm, "trajectories.csv"))
    dom = dump_dom(chromium, dpage, base + "&k=0&follow=0&track=0&hud=1")
    check("map: 32" in dom and "(local)" in dom, "follow panel does not show robot 0's map")
    plain = screenshot(chromium, dpage, base + "&k=0", os.path.join(work, "dm0.png"))
    fol = screenshot(chromium, dpage, base + "&k=0&follow=0&track=0", os.path.join(work, "dm_follow.png"))
    # 0.3 m behind robot 0 (outside its laser's field, inside the cells its
    # own disc meets: code 1) the floor is red-tinted only when followed.
    x, y, th, _ = dby[(dts[0], 0)]
    q = view.px(x - 0.3 * math.cos(th), y - 0.3 * math.sin(th))
    p0, p1 = pixel(plain, *q), pixel(fol, *q)
    check(tuple(int(v) for v in p0) == (255, 255, 255), f"map: floor behind robot 0 is {tuple(p0)} without follow")
    check(p1[0] > p1[1] + 40 and p1[0] > p1[2] + 40, f"map: robot 0's own cell is {tuple(p1)}, not red-tinted")

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("replay page checks passed in", chromium)
    return 0


if __name__ == "__main__":
    sys.exit(main())
