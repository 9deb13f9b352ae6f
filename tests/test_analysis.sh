#!/bin/sh
# test_analysis.sh - the figure scripts on synthetic CSVs (analysis/test_figures.py):
# every PNG drawn at its size and not blank, bad input rejected with exit 2.
# PYTHON may name the interpreter (Debian's, with matplotlib and numpy).
cd "$(dirname "$0")/.." || exit 1
PYTHON=${PYTHON:-/usr/bin/python3}
MPLBACKEND=Agg exec "$PYTHON" analysis/test_figures.py
