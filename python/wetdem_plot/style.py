"""The one plot style of wetdem: sizes, fonts, palette and unit strings.

Why one module: every figure of the project (`wetdem plot`, the Lees–Edwards and
particle-scenario scripts, the cohesion estimate, the doc figures of
scripts/make_doc_figures.py and examples/analysis.ipynb) reads the same sizes and colours,
so a figure from one script sits next to one from another in a paper without a change of
font, width or palette. Sized for print: one journal column is 3.4 in (86 mm) wide and
text is at least MIN_FONT_PT = 7 pt at that width; two-panel figures side by side use
TWO_COLUMN_IN. Units are the simulator's (docs/model.md §8): lengths in d̄, masses in m̄,
times in τc.

    from wetdem_plot import style
    style.apply()                          # rcParams of the house style
    fig, ax = plt.subplots(figsize=style.size(2.6))
    ax.set_ylabel(style.label("P_{\\rm cf}", style.P_UNIT))
    style.save(fig, "out.png")             # deterministic PNG (no metadata)

Only matplotlib's rcParams are touched (apply()); nothing is drawn here.
"""
import os

COLUMN_IN = 3.4  # one journal column (inches)
TWO_COLUMN_IN = 7.0  # a full page width (two columns)
MIN_FONT_PT = 7
DPI = 300

RC = {"font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7, "xtick.labelsize": 7,
      "ytick.labelsize": 7, "lines.markersize": 4, "errorbar.capsize": 2, "legend.frameon": False,
      "savefig.dpi": DPI, "axes.formatter.use_mathtext": True,
      # fixed, so that a figure renders to the same pixels wherever it is drawn
      "font.family": "DejaVu Sans", "mathtext.fontset": "dejavusans", "svg.hashsalt": "wetdem",
      "path.simplify": True}
# kept under its old name: callers import figures.STYLE
STYLE = RC

# units (docs/model.md §8)
E_UNIT = r"$\bar m\,\bar d^{2}/\tau_c^{2}$"
E_RATE_UNIT = r"$\bar m\,\bar d^{2}/\tau_c^{3}$"
P_UNIT = r"$\bar m/\tau_c^{2}$"
STRESS_UNIT = P_UNIT  # 2D stress: force per length
F_UNIT = r"$\bar m\,\bar d/\tau_c^{2}$"
D2_UNIT = r"$\bar d^{2}$"
L_UNIT = r"$\bar d$"
T_UNIT = r"$\tau_c$"
RATE_UNIT = r"$1/\tau_c$"
V_UNIT = r"$\bar d/\tau_c$"

# palette: one colour per physical meaning, the same in every figure
WET_COLOR = "tab:red"
DRY_COLOR = "black"
WET = dict(color=WET_COLOR, marker="o", label="wet")
DRY = dict(color=DRY_COLOR, marker="s", label="dry")
E_BB_COLOR = "tab:blue"
E_L_COLOR = "tab:green"
D2_COLOR = "tab:red"
DRIVEN_COLOR = "tab:blue"
FIXED_COLOR = "tab:orange"
SUM_COLOR = "0.5"
FIT_LS = "--"
CROSS_COLOR = "0.4"
BAND_COLOR = "0.85"
PHASE_STYLE = {
    "shear_servo": ("tab:orange", "phase A: top wall under $P_{\\rm init}$"),
    "shear_fixed": ("tab:blue", "phase B: both walls fixed"),
    "measure": ("tab:green", "measured cycles"),
}
CHANNELS = [
    ("e_bb", r"$E_{\rm bb}$ bridge rupture", "tab:blue"),
    ("e_damp_n", r"normal damping", "tab:orange"),
    ("e_damp_t", r"tangential damping", "tab:green"),
    ("e_slip", r"Coulomb slip", "tab:purple"),
]
SEQUENCE = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
MARKERS = "osD^v<>"
# pictures of the pack (python/wetdem_render)
WALL_DRIVEN = "#8a8a8a"
WALL_FIXED = "#bdbdbd"
CHAIN = "#000000"
BRIDGE = "#1565c0"
ARROW = "#c62828"
FORCE_CMAP = "YlOrRd"
# wetdem render --field dissipation: log colour scale of the loss rate; rates at or below
# its lower limit (none) in a near-white grey, apart from the walls' greys
DISSIPATION_CMAP = "viridis"
DISSIPATION_UNDER = "#f4f4f4"


def apply():
    """Set the house rcParams (and the Agg backend when none was chosen)."""
    import matplotlib
    matplotlib.rcParams.update(RC)


def size(height_in, columns=1):
    """(width, height) in inches: one column wide (or two)."""
    return (COLUMN_IN if columns == 1 else TWO_COLUMN_IN, height_in)


def label(symbol, unit=None, words=""):
    """An axis label: 'words $symbol$ (unit)'; symbol is TeX without $ (or '')."""
    s = (words + " " if words else "") + (f"${symbol}$" if symbol else "")
    return s.strip() + (f" ({unit})" if unit else "")


def save(fig, path, dpi=DPI, tight=True):
    """Write fig to path, deterministically: no software/date metadata in PNG or PDF, so
    the same figure gives the same bytes (scripts/make_doc_figures.py compares them)."""
    ext = os.path.splitext(path)[1].lower()
    meta = {"Software": None} if ext == ".png" else ({"CreationDate": None} if ext == ".pdf" else {})
    kw = {"bbox_inches": "tight"} if tight else {}
    fig.savefig(path, dpi=dpi, metadata=meta, **kw)
    return path


def fold_offsets(fig):
    """Move each axis's scale factor (matplotlib's '×10⁻⁵' above the axis, which collides
    with a title or the panel above) into its label: 'E (unit)' becomes 'E (10⁻⁵ unit)'.
    Call after drawing, before saving."""
    from matplotlib.ticker import ScalarFormatter
    fig.canvas.draw()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            f = axis.get_major_formatter()
            if not isinstance(f, ScalarFormatter) or axis.get_scale() != "linear":
                continue
            oom = getattr(f, "orderOfMagnitude", 0)
            if not oom or getattr(f, "offset", 0):
                continue
            f.set_scientific(False)
            f.set_useOffset(False)
            # the tick labels in units of 10^oom
            from matplotlib.ticker import FuncFormatter
            scale = 10.0 ** oom
            axis.set_major_formatter(FuncFormatter(lambda v, _p, s=scale: f"{v / s:g}"))
            text = axis.label.get_text()
            factor = rf"$10^{{{oom}}}$"
            if text.endswith(")") and "(" in text:
                k = text.rindex("(")
                text = text[:k + 1] + factor + " " + text[k + 1:]
            else:
                text = f"{text} ({factor})"
            axis.label.set_text(text)
    return fig
