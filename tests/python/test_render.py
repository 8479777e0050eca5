#!/usr/bin/env python3
"""`wetdem render` draws a correct picture and a movie, headless.

Why these checks: a picture can be "produced" and still be wrong (blank, stretched, the
walls missing). So beyond existence and size, the test finds the grey top/bottom walls
in the pixels and checks that their extent in pixels has the aspect of their extent in
d̄ (no stretching), and that the picture has content (pixel variance, coloured disks,
black force chains). The movie is checked with ffprobe: H.264, yuv420p, one frame per
snapshot of the cycle. No display is used (DISPLAY unset, MPLBACKEND=Agg).

Run by CTest with WETDEM_BINARY and WETDEM_PYTHON_DIR set; exits non-zero on failure.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
PYDIR = os.environ.get("WETDEM_PYTHON_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
RENDER = os.path.join(PYDIR, "render.py")
SHEAR = ["--set", "protocol.period=200", "--set", "protocol.servo_min_cycles=0", "--set", "protocol.servo_max_cycles=0",
         "--set", "protocol.fixed_min_cycles=0", "--set", "protocol.fixed_max_cycles=0",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=100",
         "--set", "output.snapshot_every=1000"]

sys.path.insert(0, PYDIR)
from wetdem_render import draw  # noqa: E402
from wetdem_render.runfiles import read_vtp  # noqa: E402


def env():
    e = dict(os.environ)
    e.pop("DISPLAY", None)
    e.pop("WAYLAND_DISPLAY", None)
    e["MPLBACKEND"] = "Agg"
    e["WETDEM_PYTHON_DIR"] = PYDIR
    return e


def sh(cmd, expect=0):
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env())
    assert r.returncode == expect, f"{' '.join(cmd)}: exit {r.returncode}, expected {expect}\n{r.stdout}\n{r.stderr}"
    print(f"  {' '.join(os.path.basename(c) if k < 2 else c for k, c in enumerate(cmd))}: {time.time() - t0:.1f} s")
    return r


def rgb(hexcolor):
    return np.array([int(hexcolor[k:k + 2], 16) for k in (1, 3, 5)])


def check_png(path, particles_vtp, min_bytes=20_000):
    import matplotlib.image as mpimg

    assert os.path.exists(path), f"{path} was not written"
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    size = os.path.getsize(path)
    assert min_bytes < size < 5_000_000, f"{path}: implausible size {size} bytes"
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[2] in (3, 4), f"unexpected image shape {img.shape}"
    h, w = img.shape[:2]
    assert w >= 600 and h >= 200, f"picture too small: {w}x{h}"
    px = np.round(img[:, :, :3] * 255).astype(int)
    assert px.std() > 20, f"picture nearly blank (pixel std {px.std():.1f})"
    white = np.all(px >= 250, axis=2)
    assert white.mean() < 0.8, f"picture mostly white ({white.mean():.0%})"
    # coloured (not grey) disks and black chain lines are present
    chroma = px.max(axis=2) - px.min(axis=2)
    assert (chroma > 60).mean() > 0.1, "too few coloured pixels: are the disks coloured by force?"
    assert np.all(px < 40, axis=2).mean() > 0.005, "hardly any black pixels: no force chains?"

    # the grey top/bottom walls: their pixel extent has the aspect of their extent in d̄
    # (rows: those mostly grey; columns: counted in those rows only, since the antialiased
    # edges of other disks, the side walls' ones above all, hold a few pixels of the same grey)
    grey = np.all(np.abs(px - rgb(draw.WALL_DRIVEN)) <= 1, axis=2)
    rows = np.flatnonzero(grey.sum(axis=1) > 0.2 * w)
    cc = grey[rows].sum(axis=0)
    cols = np.flatnonzero(cc >= 0.3 * np.median(cc[cc > 0])) if len(rows) else np.zeros(0, int)
    assert len(rows) > 10 and len(cols) > 100, "the grey walls are not found in the picture"
    p = read_vtp(particles_vtp)
    wall, xy, r = p["point"]["wall"], p["points"], p["point"]["radius"]
    sel = (wall == 0) | (wall == 1)
    ex = np.max(xy[sel, 0] + r[sel]) - np.min(xy[sel, 0] - r[sel])
    ey = np.max(xy[sel, 1] + r[sel]) - np.min(xy[sel, 1] - r[sel])
    sx = (cols.max() - cols.min() + 1) / ex
    sy = (rows.max() - rows.min() + 1) / ey
    assert abs(sx / sy - 1) < 0.03, f"picture stretched: {sx:.2f} px/d̄ in x, {sy:.2f} px/d̄ in y"
    print(f"    {os.path.basename(path)}: {w}x{h} px, {size / 1e3:.0f} kB, {sx:.2f} / {sy:.2f} px per d̄ (x / y)")


def ffprobe(path):
    r = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
                        "stream=codec_name,pix_fmt,width,height,nb_read_frames", "-of", "json", path],
                       capture_output=True, text=True)
    assert r.returncode == 0, f"ffprobe {path}: {r.stderr}"
    return json.loads(r.stdout)["streams"][0]


def main():
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="wetdem_render_") as tmp:
        out = os.path.join(tmp, "shear")
        sh([BIN, "run", "--out", out, "-q"] + SHEAR)
        with open(os.path.join(out, "snapshots", "index.csv")) as f:
            index = list(csv.DictReader(f))
        with open(os.path.join(out, "cycles.csv")) as f:
            cycle = list(csv.DictReader(f))[-1]
        last = len(index) - 1

        # the picture, through the wetdem command (default: last snapshot, DIR/render/)
        sh([BIN, "render", out])
        png = os.path.join(out, "render", f"snapshot_{last:06d}.png")
        check_png(png, os.path.join(out, index[-1]["particles"]))

        # a chosen snapshot, low resolution, explicit output, 256 colours
        png2 = os.path.join(tmp, "pick.png")
        sh([sys.executable, RENDER, out, "--snapshot", "3", "--out", png2, "--dpi", "80", "--palette"])
        check_png(png2, os.path.join(out, index[3]["particles"]), min_bytes=5_000)

        # the movie of the last complete cycle
        if shutil.which("ffmpeg") and shutil.which("ffprobe"):
            mp4 = os.path.join(tmp, "cycle.mp4")
            sh([sys.executable, RENDER, out, "--movie", "--out", mp4, "--dpi", "40", "--fps", "5"])
            n_frames = sum(int(cycle["start_step"]) <= int(s["step"]) <= int(cycle["end_step"]) for s in index)
            s = ffprobe(mp4)
            assert s["codec_name"] == "h264" and s["pix_fmt"] == "yuv420p", s
            assert int(s["nb_read_frames"]) == n_frames, f"{s['nb_read_frames']} frames, {n_frames} snapshots in the cycle"
            assert s["width"] % 2 == 0 and s["height"] % 2 == 0 and s["width"] > 2 * s["height"], s
            assert not os.path.exists(os.path.splitext(mp4)[0] + "_frames"), "frames not cleaned up"
            # the documented one-word form through the wetdem command
            sh([BIN, "render", out, "movie"])
            s = ffprobe(os.path.join(out, "render", "movie.mp4"))
            assert int(s["nb_read_frames"]) == n_frames, s
            print(f"    movies: {n_frames} frames each")
        else:
            print("  (ffmpeg/ffprobe not installed: movie not checked)")

        # a particles scenario (no walls rows, no cycles) renders too
        pcsv = os.path.join(tmp, "p.csv")
        with open(pcsv, "w") as f:
            f.write("x,y,vx,vy,omega,d,group\n0,0,0.1,0,0,1,system\n1.02,0,-0.1,0,0,1.1,system\n"
                    "0.5,0.95,0,-0.05,0,0.9,system\n2.5,0,0,0,0,1,fixed\n")
        pout = os.path.join(tmp, "particles")
        sh([BIN, "run", "--out", pout, "-q", "--set", "scenario.type=particles", "--set", f"particles.file={pcsv}",
            "--set", "time.t_end=4", "--set", "output.snapshot_every=50"])
        png3 = os.path.join(tmp, "particles.png")
        sh([sys.executable, RENDER, pout, "--out", png3, "--dpi", "60"])
        assert os.path.getsize(png3) > 3_000

        # a run without snapshots (none periodic, the final one switched off): a clear
        # error, not a traceback
        nout = os.path.join(tmp, "nosnap")
        sh([BIN, "run", "--out", nout, "-q", "--set", "scenario.type=particles", "--set", f"particles.file={pcsv}",
            "--set", "time.t_end=1", "--set", "output.final_snapshot=false"])
        r = sh([sys.executable, RENDER, nout], expect=2)
        assert "snapshot_every" in r.stderr and "Traceback" not in r.stderr, r.stderr
    print(f"test_render: ok ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
