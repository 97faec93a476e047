# SPDX-License-Identifier: GPL-3.0-or-later
"""The report's figures (scripts/paperFigures.py, docs/report.md): one module
per figure, all drawn with matplotlib (Agg, headless) from a case's outputs."""
