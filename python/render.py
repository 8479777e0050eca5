#!/usr/bin/env python3
"""wetdem render DIR [options]: pictures of the pack (PNG) and a movie of a shear cycle (MP4).

Why a script: the simulator writes VTK snapshots for ParaView/OVITO; this draws the
paper's Fig. 2 from the same files without either tool, without a display (Agg) and
with only numpy + matplotlib (+ Debian's ffmpeg for the movie). See docs/visualization.md.

  wetdem render DIR                     last snapshot -> DIR/render/snapshot_NNNNNN.png
  wetdem render DIR --snapshot 12       snapshot 12 (the NNNNNN of its file names)
  wetdem render DIR --step 416280       the snapshot nearest to that step
  wetdem render DIR movie               the last complete shear cycle -> DIR/render/movie.mp4
  wetdem render DIR --movie             the same
  wetdem render DIR --movie --cycle 5   cycle 5 (cycles.csv numbering)
  wetdem render DIR --movie --steps A:B the snapshots with A <= step <= B
  wetdem render DIR --field dissipation each disk's loss rate (log colour scale; needs a run with
                                        output.dissipation = true), all channels or --channel
                                        damp_n|damp_t|slip|bb; also with movie / --movie
"""
import argparse
import os
import sys
import time

os.environ.setdefault("MPLBACKEND", "Agg")
import matplotlib  # noqa: E402

matplotlib.use("Agg")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wetdem_render import movie  # noqa: E402
from wetdem_render.runfiles import Run, RunFileError  # noqa: E402


def parse_steps(text):
    try:
        a, b = text.split(":")
        lo = int(a) if a else -(1 << 62)
        hi = int(b) if b else (1 << 62)
    except ValueError as e:
        raise RunFileError(f"--steps {text}: expected A:B (either may be empty), e.g. --steps 400000:500000") from e
    return lo, hi


def main(argv=None):
    ap = argparse.ArgumentParser(prog="wetdem render", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="run output directory (written with output.snapshot_every > 0)")
    ap.add_argument("what", nargs="?", choices=("picture", "movie"), default="picture",
                    help="a picture of one snapshot (default) or a movie (same as --movie)")
    ap.add_argument("--snapshot", default="last", help="snapshot number, 'first' or 'last' (default last)")
    ap.add_argument("--step", type=int, default=None, help="the snapshot nearest to this step")
    ap.add_argument("--out", default=None,
                    help="output file: the PNG (default DIR/render/snapshot_NNNNNN.png), with --movie the MP4 "
                         "(default DIR/render/movie.mp4); with --field dissipation the default names end in "
                         "_dissipation_CHANNEL")
    ap.add_argument("--movie", action="store_true", help="render a cycle's snapshots and encode an MP4 (ffmpeg)")
    ap.add_argument("--cycle", type=int, default=None, help="with --movie: the cycle (default: the last complete one)")
    ap.add_argument("--steps", default=None, help="with --movie: frames from the snapshots with A <= step <= B")
    ap.add_argument("--fps", type=float, default=12.0, help="movie frames per second (default 12)")
    ap.add_argument("--dpi", type=float, default=None, help="resolution (default 150 for a PNG, 100 for a movie)")
    ap.add_argument("--width", type=float, default=10.0, help="picture width in inches (default 10)")
    ap.add_argument("--field", choices=movie.fields.FIELDS, default="fn_norm",
                    help="what the system disks show: fn_norm (total normal force over its mean, the default) or "
                         "dissipation (each particle's loss rate in m̄ d̄²/τc³: its shares of the losses at the shown "
                         "snapshot minus those at the previous snapshot, over their time difference; for the first "
                         "snapshot its shares over t; log colour scale; needs output.dissipation = true)")
    ap.add_argument("--channel", choices=list(movie.fields.CHANNELS), default="total",
                    help="with --field dissipation: the loss channel: normal dashpot (damp_n), tangential dashpot "
                         "(damp_t), Coulomb slip (slip), bridge rupture (bb) or their sum (total, the default)")
    ap.add_argument("--vmax", type=float, default=None,
                    help="upper colour limit: of fn_norm (default 3; lower is 0), of the loss rate (default: the "
                         "99th percentile of the system disks' positive rates, over all frames of a movie)")
    ap.add_argument("--vmin", type=float, default=None,
                    help="with --field dissipation: lower colour limit of the loss rate (default: the 1st percentile of the "
                         "positive rates, at most 10^5 below the upper limit; with --vmax alone, --vmax / 1000); rates at or below it (none) are drawn light grey")
    ap.add_argument("--palette", action="store_true", help="PNG with 256 colours (about 3x smaller, for documents)")
    ap.add_argument("--no-arrows", action="store_true", help="no wall motion arrows")
    ap.add_argument("--keep-frames", action="store_true", help="with --movie: keep the PNG frames next to the MP4")
    argv = sys.argv[1:] if argv is None else list(argv)
    # `wetdem render DIR -- --movie` passes the "--" through: it separates nothing here
    a = ap.parse_args([x for x in argv if x != "--"])

    try:
        field = movie.Field(a.field, a.channel, a.vmin, a.vmax)
        run = Run(a.dir)
        render_dir = os.path.join(run.dir, "render")
        t0 = time.time()
        if a.movie or a.what == "movie":
            hint = None
            if a.steps is not None:
                frames = run.step_frames(*parse_steps(a.steps))
                what = f"steps {a.steps}"
            elif not run.cycles and a.cycle is None:
                frames = run.snapshots
                what = "all snapshots (no complete cycle recorded)"
            else:
                hint, frames = run.cycle_frames(a.cycle)
                what = f"cycle {hint['cycle']} ({hint['phase']}, steps {hint['start_step']}–{hint['end_step']})"
            tag = "" if a.field == "fn_norm" else f"_dissipation_{a.channel}"
            out = a.out or os.path.join(render_dir, f"movie{tag}.mp4")
            os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
            print(f"render: {len(frames)} frames of {what}")
            movie.make_movie(run, frames, out, fps=a.fps, dpi=a.dpi or 100, width_in=a.width, cycle_hint=hint,
                             arrows=not a.no_arrows, keep_frames=a.keep_frames, field=field)
            dt = time.time() - t0
            print(f"render: wrote {out} ({len(frames)} frames at {a.fps:g} fps, {dt:.1f} s, "
                  f"{dt / max(1, len(frames)):.2f} s per frame)")
        else:
            snap = run.snapshot_near_step(a.step) if a.step is not None else run.snapshot(a.snapshot)
            tag = "" if a.field == "fn_norm" else f"_dissipation_{a.channel}"
            out = a.out or os.path.join(render_dir, f"snapshot_{snap['index']:06d}{tag}.png")
            movie.render_snapshot(run, snap, out, dpi=a.dpi or 150, width_in=a.width, arrows=not a.no_arrows,
                                  palette=a.palette, field=field)
            print(f"render: wrote {out} (snapshot {snap['index']}, step {snap['step']}, {time.time() - t0:.1f} s)")
    except RunFileError as e:
        print(f"wetdem render: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
