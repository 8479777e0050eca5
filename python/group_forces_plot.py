#!/usr/bin/env python3
"""group_forces_plot.py RUN --out PNG: what the walls of a user-built cell feel.

From a run's timeseries.csv (the `particles` scenario, or any run): the x forces of the
system on the `driven` and `fixed` groups (columns driven_fx, fixed_fx) against time,
their sum (minus the rate of change of the pack's momentum), and the cumulative work of
the driven group (driven_work) against the losses (e_l_direct + e_bb).
docs/experiments/particles.md. The style is wetdem_plot.style's (one column wide).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402

from wetdem_plot import fits as F  # noqa: E402
from wetdem_plot import stats as S  # noqa: E402
from wetdem_plot import style as ST  # noqa: E402

COLUMNS = ["t", "driven_fx", "fixed_fx", "driven_work", "e_l_direct", "e_bb"]


def figure(t):
    """The figure from a table with COLUMNS (a DataFrame or a dict of arrays)."""
    import matplotlib.pyplot as plt
    ST.apply()
    c = {k: np.asarray(t[k], dtype=float) for k in COLUMNS}
    fig, (ax, bx) = plt.subplots(2, 1, figsize=ST.size(5.4))
    # the mean over the second half of the run ± its standard error (the samples are
    # correlated: stats.series_stats corrects for it, docs/statistics.md)
    late = c["t"] > 0.5 * np.nanmax(c["t"])
    t_half = 0.5 * float(np.nanmax(c["t"]))

    def mean_pm(y):
        r = S.series_stats(y[late])
        return F.pm_round(r["mean"], r["se"], 2)

    ax.plot(c["t"], c["driven_fx"], lw=0.8, color=ST.DRIVEN_COLOR,
            label=f"driven (top row): {mean_pm(c['driven_fx'])}")
    ax.plot(c["t"], c["fixed_fx"], lw=0.8, color=ST.FIXED_COLOR,
            label=f"fixed (bottom row): {mean_pm(c['fixed_fx'])}")
    ax.plot(c["t"], c["driven_fx"] + c["fixed_fx"], lw=0.6, color=ST.SUM_COLOR,
            label=f"sum: {mean_pm(c['driven_fx'] + c['fixed_fx'])}")
    ax.axhline(0, color="k", lw=0.4)
    ax.set_xlabel(ST.label("t", ST.T_UNIT, "time"))
    ax.set_ylabel(ST.label("F_x", ST.F_UNIT, "force of the pack\non the row,"))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=1, borderaxespad=0.0,
              title=rf"mean over $t$ > {t_half:.0f} $\tau_c$ ± standard error ({ST.F_UNIT})",
              title_fontsize=7)
    ax.set_title("(a) the x force of the pack on the walls' rows")
    bx.plot(c["t"], c["driven_work"], lw=1.0, color=ST.DRIVEN_COLOR, label=r"work of the driven row $W$")
    bx.plot(c["t"], c["e_l_direct"] + c["e_bb"], lw=1.0, ls="--", color=ST.E_L_COLOR,
            label=r"losses $E_{\rm l} + E_{\rm bb}$")
    bx.set_xlabel(ST.label("t", ST.T_UNIT, "time"))
    bx.set_ylabel(ST.label("", ST.E_UNIT, "cumulative energy"))
    bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=2, borderaxespad=0.0)
    bx.set_title("(b) the driven row's work and where it went")
    fig.subplots_adjust(hspace=1.05)
    ST.fold_offsets(fig)
    return fig


def main(argv=None):
    ap = argparse.ArgumentParser(prog="group_forces_plot.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    import pandas as pd

    t = pd.read_csv(os.path.join(a.run, "timeseries.csv"))
    ST.save(figure(t), a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
