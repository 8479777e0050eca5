"""Pictures and movies of a wetdem pack, drawn from the run's VTK snapshots.

Why a package of its own: the renderer must work on a machine that has only numpy and
matplotlib (no VTK, no display), so it reads the ASCII VTK XML files the simulator
writes with xml.etree, and draws with matplotlib's Agg backend. `python/render.py` is
the command line (`wetdem render DIR ...` runs it); the pieces are importable for tests:

  runfiles  the run directory: snapshot index, .vtp reader, cycles, timeseries, config
  draw      one picture of the pack (disks, walls, force chains, bridges, colour bar)
  movie     the frames of one shear cycle, encoded to MP4 with ffmpeg
"""
