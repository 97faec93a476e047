#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The rule of `scripts/ansatzStudy.py --choose` ("model only what the scene
needs") on stored studies (--merge, no runs): synthetic CSVs whose answers are
known by construction.

  * F2 = 20, 15, 12, 11.9, 11.89, 11.889 N for degrees 3..8 (F1 and the tip
    rotation constant): the changes (relative to the higher degree's F2) are
    0.33, 0.25, 0.0084, 0.00084, 0.000084, so with tolerance 0.01 the first
    degree within 1% of both neighbours is 6;
  * the same with F1 jumping by 5% of F2 at degree 7: 6 -> 7 fails, 7 -> 8
    and 8 -> 9 pass, so degree 8;
  * a sequence that never settles: exit 2 and the sentence that says so.

Usage: ansatzChooseTest.py WORK_DIR; prints "ansatzChooseTest: OK" or FAILED."""
import csv
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = os.path.join(HERE, "..", "..", "scripts", "ansatzStudy.py")


def write(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["basis", "degree", "oddInY", "coordinates", "airyOrder", "F2_N", "F1_N",
                                          "tipRotation_deg", "wall_s"])
        w.writeheader()
        for d, F2, F1 in rows:
            w.writerow({"basis": "legendre", "degree": d, "oddInY": 0, "coordinates": d, "airyOrder": 8,
                        "F2_N": F2, "F1_N": F1, "tipRotation_deg": 130.0, "wall_s": 1.0})


def choose(path, tolerance, max_degree):
    p = subprocess.run([sys.executable, STUDY, "--merge", path, "--basis", "legendre", "--choose", str(tolerance),
                        "--max-degree", str(max_degree)], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def main():
    work = sys.argv[1]
    os.makedirs(work, exist_ok=True)
    failures = []
    settling = [(3, 20.0, 5.0), (4, 15.0, 5.0), (5, 12.0, 5.0), (6, 11.9, 5.0), (7, 11.89, 5.0), (8, 11.889, 5.0)]
    path = os.path.join(work, "settling.csv")
    write(path, settling)
    status, out = choose(path, 0.01, 8)
    if status != 0 or "chosen: complete degree 6," not in out:
        failures.append("settling F2: expected degree 6 (exit 0), got exit %d:\n%s" % (status, out))
    if "change from degree 3: 0.33" not in out:
        failures.append("the change from degree 3 to 4 (5 N, 0.33 of F2 at degree 4) is not reported:\n" + out)
    jump = [(d, F2, F1 + (0.05 * F2 if d >= 7 else 0.0)) for d, F2, F1 in settling] + [(9, 11.8889, 5.59445)]
    path = os.path.join(work, "jump.csv")
    write(path, jump)
    status, out = choose(path, 0.01, 9)
    if status != 0 or "chosen: complete degree 8," not in out:
        failures.append("F1 jumping at degree 7: expected degree 8 (exit 0), got exit %d:\n%s" % (status, out))
    path = os.path.join(work, "never.csv")
    write(path, [(d, 20.0 * 0.9 ** d, 5.0) for d in range(3, 9)])
    status, out = choose(path, 0.01, 8)
    if status != 2 or "has not converged" not in out:
        failures.append("a sequence falling 10%% per degree: expected exit 2 and 'has not converged', got exit %d:"
                        "\n%s" % (status, out))
    if failures:
        print("ansatzChooseTest: FAILED\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("ansatzChooseTest: OK")


if __name__ == "__main__":
    main()
