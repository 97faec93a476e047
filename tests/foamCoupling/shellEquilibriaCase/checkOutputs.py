#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks the files shellEquilibria wrote, independently of its own summary:
the CSV columns, that every row is an equilibrium branch point with a
consistent stability flag, the JSON thresholds against the CSV (F1 < F2, and
the sweep has three equilibria strictly between them and one outside), and a
non-empty PNG."""
import csv
import json
import os
import sys

d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "branches.csv"))))
assert rows, "branches.csv is empty"
expected = ["F_N", "branch", "stable", "q1", "q3", "q4", "tipDeflection_m", "smallestEigenvalue_J"]
assert list(rows[0].keys()) == expected, rows[0].keys()
for r in rows:
    assert (float(r["smallestEigenvalue_J"]) > 0) == (r["stable"] == "1"), r
t = json.load(open(os.path.join(d, "thresholds.json")))
F1, F2 = t["F1"], t["F2"]
assert F1 is not None and F2 is not None and 0 < F1 < F2, (F1, F2)
assert t["monostableUnloaded"] is True
count = {}
for r in rows:
    count[float(r["F_N"])] = count.get(float(r["F_N"]), 0) + 1
for F, n in count.items():
    if F1 + 1e-6 < F < F2 - 1e-6:
        assert n == 3, (F, n)
    elif F < F1 - 1e-6 or F > F2 + 1e-6:
        assert n == 1, (F, n)
assert os.path.getsize(os.path.join(d, "branches.png")) > 10000
print("checkOutputs: OK", F1, F2)
