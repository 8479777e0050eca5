"""Figures of the paper from wetdem outputs (python/plot_paper.py; `wetdem plot DIR`).

Why a package: the readers (data), the fits (fits) and the figures (figures) are shared by
plot_paper.py and its test (tests/python/test_plots.py), which builds a synthetic sweep
with known slopes and checks the fits the figures report. Only numpy and matplotlib
(Debian's python3-numpy, python3-matplotlib), drawn headless with the Agg backend.
"""
