#!/usr/bin/env python3
"""python/event_measures.py on a two-run sweep (the default reading and bridges formed at
a distance, a short shear-cell protocol): its measures are what the readings mean.

  - events.csv's rupture and formation rows in the measured cycles equal cycles.csv's
    n_ruptured and n_formed (the script refuses otherwise);
  - `paper` forms every bridge at contact (gap ≤ 0, no formation apart), `distance` every
    one apart at S ≈ S_max (gap > 0);
  - the estimator recovers (almost) every rupture when N_b is sampled every step and
    fewer at T/72; shares and fractions lie in [0, 1].
Run by CTest with WETDEM_BINARY (skipped without it).
"""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
SWEEP = """[sweep]
seeds = [1]
[set]
"shear_cell.lx" = 12.0
"shear_cell.ly" = 8.0
"protocol.period" = 300.0
"protocol.compress_max_time" = 100.0
"protocol.servo_min_cycles" = 1
"protocol.servo_max_cycles" = 1
"protocol.fixed_min_cycles" = 1
"protocol.fixed_max_cycles" = 1
"protocol.measure_cycles" = 2
"protocol.p_init" = 0.06
[[variant]]
name = "paper"
[[variant]]
name = "distance"
"capillary.formation" = "distance"
"""


def main():
    exe = os.environ.get("WETDEM_BINARY")
    if not exe:
        print("skip: WETDEM_BINARY not set")
        return 77
    import pandas as pd
    with tempfile.TemporaryDirectory(prefix="wetdem_evm_") as tmp:
        sw = os.path.join(tmp, "s.toml")
        with open(sw, "w") as f:
            f.write(SWEEP)
        out = os.path.join(tmp, "out")
        r = subprocess.run([exe, "sweep", sw, "--jobs", "2", "--out", out, "-q"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr[-3000:]
        r = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "python", "event_measures.py"), out],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        t = pd.read_csv(os.path.join(out, "events_measures.csv")).set_index("reading")
        assert set(t.index) == {"paper", "distance"}, t.index
        for reading, row in t.iterrows():
            assert row.ruptures_per_particle_cycle > 0, (reading, row.ruptures_per_particle_cycle)
            for c in ("wall_share_e_bb", "reform_within_T72", "never_reformed", "form_distance_share", "rec_T72"):
                assert 0.0 <= row[c] <= 1.0, (reading, c, row[c])
            assert 0.9 <= row.rec_1step <= 1.0, (reading, row.rec_1step)
            assert row.rec_T72 <= row.rec_1step + 1e-12, (reading, row.rec_T72, row.rec_1step)
        assert t.loc["paper", "form_distance_share"] == 0.0 and t.loc["paper", "gap_form_median"] <= 0.0
        assert t.loc["distance", "form_distance_share"] == 1.0 and t.loc["distance", "gap_form_median"] > 0.0
        print(t.round(4).to_string())
    print("event_measures: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
