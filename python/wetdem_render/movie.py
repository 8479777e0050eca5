"""Frames of a run's snapshots, and an MP4 of them made by ffmpeg.

Why: a movie of one shear cycle shows the force network building up and breaking as
the walls bend, which no single picture does. Every frame shares one layout and one
set of axis limits (the union of the frames' extents) and fixed colour limits, so the
frames compare and ffmpeg gets a constant, even frame size. ffmpeg (Debian's, with
libx264) encodes H.264 in yuv420p, which every player plays.
"""
import os
import shutil
import subprocess

from . import draw, fields
from .runfiles import RunFileError, read_vtp


def snapshot_info(run, snap, particles, cycle_hint=None):
    """The corner text's values for one snapshot."""
    f = particles["field"]
    step = int(f.get("step", snap["step"]))
    info = {"t": float(f.get("TimeValue", snap["t"])), "step": step, "phase": run.phase_at(step),
            "title": os.path.basename(run.dir)}
    box = {}
    for ax_ in ("x", "y"):
        if run.cfg("domain", f"periodic_{ax_}", False):
            box[ax_] = (float(run.cfg("domain", f"{ax_}lo")), float(run.cfg("domain", f"{ax_}hi")))
    info["periodic"] = box
    if run.is_shear_cell:
        info["alpha_deg"] = float(f["alpha_deg"]) if "alpha_deg" in f else None
        pos = None
        if cycle_hint is not None and cycle_hint["start_step"] <= step <= cycle_hint["end_step"]:
            c = cycle_hint
            pos = (c["cycle"], (step - c["start_step"]) / (c["end_step"] - c["start_step"]))
        else:
            pos = run.cycle_position(step)
        if pos is not None:
            info["cycle"], info["cycle_fraction"] = pos
        info["wall_rate"] = run.wall_rate(step)
        if info["phase"] == "done":
            # the last snapshot closes the last cycle: name that cycle's phase
            for c in run.cycles:
                if c["end_step"] == step:
                    info["phase"] = f"{c['phase']} (end of run)"
    return info


class Field:
    """What the disks show: `name` one of fields.FIELDS; for "dissipation" the channel and
    the colour limits (None: automatic, fields.auto_limits)."""

    def __init__(self, name="fn_norm", channel="total", vmin=None, vmax=None):
        if name not in fields.FIELDS:
            raise RunFileError(f"--field {name}: one of {', '.join(fields.FIELDS)}")
        if channel not in fields.CHANNELS:
            raise RunFileError(f"--channel {channel}: one of {', '.join(fields.CHANNELS)}")
        if name == "dissipation" and vmin is not None and vmax is not None and not 0 < vmin < vmax:
            raise RunFileError(f"--vmin {vmin:g} --vmax {vmax:g}: a log colour scale needs 0 < vmin < vmax")
        if name == "dissipation" and any(v is not None and not v > 0 for v in (vmin, vmax)):
            raise RunFileError("--vmin/--vmax of --field dissipation: a log colour scale needs limits > 0")
        self.name, self.channel, self.vmin, self.vmax = name, channel, vmin, vmax

    def rates(self, run, snap, particles, previous=None):
        return fields.loss_rate(run, snap, particles, self.channel, previous)

    def limits(self, rate_arrays):
        lo, hi = fields.auto_limits(rate_arrays)
        vmax = self.vmax if self.vmax is not None else hi
        vmin = self.vmin if self.vmin is not None else (lo if self.vmax is None else vmax / 1e3)
        if not vmin < vmax:
            raise RunFileError(f"--vmin {vmin:g} is not below the colour range's upper limit {vmax:g}")
        return vmin, vmax

    def colour(self, run, snap, particles, limits=None, rate=None):
        if self.name == "fn_norm":
            return fields.fn_norm(particles, self.vmax)
        rate, how = rate if rate is not None else self.rates(run, snap, particles)
        sysm = particles["point"]["group"] == draw.GROUP_SYSTEM
        vmin, vmax = limits or self.limits([rate[sysm]])
        return fields.dissipation(rate, how, self.channel, vmin, vmax)


def render_snapshot(run, snap, out_png, dpi=150, width_in=10.0, vmax=None, limits=None, cycle_hint=None,
                    arrows=True, data=None, palette=False, field=None, colour_limits=None, rate=None):
    """Draw one snapshot to a PNG file; returns the path. `palette`: store it with 256
    colours (about a third of the size; needs Pillow, which matplotlib depends on).
    `field`: a Field (default fn_norm with `vmax`); `colour_limits`, `rate`: a movie's
    common colour limits and the frame's rates, computed once for all its frames."""
    import matplotlib.pyplot as plt

    if data is None:
        data = load(snap)
    particles, contacts = data
    field = field or Field("fn_norm", vmax=vmax)
    colour = field.colour(run, snap, particles, colour_limits, rate)
    info = snapshot_info(run, snap, particles, cycle_hint)
    lim = limits or draw.extent([particles], periodic=info["periodic"])
    fig, ax, cax = draw.make_figure(lim, width_in=width_in, dpi=dpi)
    # thinner chain lines over the loss rate: the disks' colours are the picture there
    draw.draw(fig, ax, cax, particles, contacts, info, arrows=arrows, colour=colour,
              chain_width=0.7 if field.name == "fn_norm" else 0.35)
    os.makedirs(os.path.dirname(os.path.abspath(out_png)), exist_ok=True)
    fig.savefig(out_png, dpi=dpi, facecolor="white")
    plt.close(fig)
    if palette:
        quantize_png(out_png)
    return out_png


def quantize_png(path):
    """Store a PNG with a 256-colour palette: libimagequant when Pillow has it (no visible
    banding in the colour bar), else Pillow's octree."""
    from PIL import Image, features

    with Image.open(path) as im:
        rgb = im.convert("RGB")
    liq = hasattr(Image, "Quantize") and features.check("libimagequant")
    method = Image.Quantize.LIBIMAGEQUANT if liq else (Image.Quantize.FASTOCTREE if hasattr(Image, "Quantize") else 2)
    rgb.quantize(colors=256, method=method).save(path, optimize=True)


def load(snap, contacts=True):
    if not os.path.exists(snap["particles"]):
        raise RunFileError(
            f"{snap['particles']} is missing (snapshot_format = \"lammps\" writes no .vtp files: "
            "use output.snapshot_format = \"vtp\" or \"both\" to render)")
    particles = read_vtp(snap["particles"])
    contacts = read_vtp(snap["contacts"]) if contacts and os.path.exists(snap["contacts"]) else None
    return particles, contacts


def ffmpeg_path():
    for p in ("/usr/bin/ffmpeg", shutil.which("ffmpeg")):
        if p and os.path.exists(p):
            return p
    return None


def frame_rates(run, frames, data, field):
    """Each frame's (loss rate, how) for --field dissipation (None otherwise), each from
    the run's previous snapshot (the previous frame where it is one), and the colour
    limits common to all frames."""
    if field.name != "dissipation":
        return [None] * len(frames), None
    rates, prev = [], None
    for s, (particles, _) in zip(frames, data):
        if prev is not None and prev[0]["index"] != s["index"] - 1:
            prev = None
        rates.append(field.rates(run, s, particles, prev))
        prev = (s, particles)
    sysm = [d[0]["point"]["group"] == draw.GROUP_SYSTEM for d in data]
    return rates, field.limits([r[0][m] for r, m in zip(rates, sysm)])


def make_movie(run, frames, out_mp4, fps=12, dpi=100, width_in=10.0, vmax=None, cycle_hint=None, arrows=True,
               keep_frames=False, log=print, field=None):
    """Render `frames` (snapshot entries) and encode them to `out_mp4`. Returns the path."""
    ffmpeg = ffmpeg_path()
    if ffmpeg is None:
        raise RunFileError("ffmpeg is not installed (Debian: apt-get install ffmpeg)")
    if len(frames) < 2:
        raise RunFileError(f"only {len(frames)} snapshot(s) in the chosen range: a movie needs at least 2 "
                           "(write snapshots more often, e.g. --set output.snapshot_every=2000)")
    data = [load(s) for s in frames]
    field = field or Field("fn_norm", vmax=vmax)
    rates, climits = frame_rates(run, frames, data, field)
    lim = draw.extent([d[0] for d in data], periodic=snapshot_info(run, frames[0], data[0][0])["periodic"])
    frame_dir = os.path.splitext(out_mp4)[0] + "_frames"
    if os.path.isdir(frame_dir):
        shutil.rmtree(frame_dir)
    os.makedirs(frame_dir)
    for k, (s, d) in enumerate(zip(frames, data)):
        render_snapshot(run, s, os.path.join(frame_dir, f"frame_{k:05d}.png"), dpi=dpi, width_in=width_in,
                        limits=lim, cycle_hint=cycle_hint, arrows=arrows, data=d, field=field, colour_limits=climits,
                        rate=rates[k])
        if log and (k + 1) % 10 == 0:
            log(f"  frame {k + 1}/{len(frames)}")
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-framerate", str(fps), "-i", os.path.join(frame_dir, "frame_%05d.png"),
           "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "23",
           "-movflags", "+faststart", out_mp4]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RunFileError(f"ffmpeg failed ({res.returncode}): {res.stderr.strip()}\n(frames kept in {frame_dir})")
    if not keep_frames:
        shutil.rmtree(frame_dir)
    return out_mp4
