# SPDX-License-Identifier: GPL-3.0-or-later
"""The loop's record: every finished step, written atomically after each
one (a killed loop resumes at the first unfinished step and never recomputes
a finished one), and the outputs made from it: loop.csv, solves.csv,
loop.json, loop.png, shapes.pvd."""
import csv
import json
import os


def atomic_write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Record:
    def __init__(self, out_dir, fingerprint, names):
        self.dir = out_dir
        os.makedirs(os.path.join(out_dir, "shapes"), exist_ok=True)
        self.path = os.path.join(out_dir, "progress.json")
        self.fingerprint, self.names = fingerprint, names
        self.steps, self.start = [], None

    def load(self, fresh):
        if fresh or not os.path.isfile(self.path):
            return
        with open(self.path) as f:
            data = json.load(f)
        if data.get("fingerprint") != self.fingerprint:
            raise RuntimeError(f"{self.path} belongs to a different loop set-up (system/velocityLoop or "
                               "constant/shellProperties changed): run with --fresh to start over")
        self.steps, self.start = data["steps"], data.get("start")

    def save(self):
        atomic_write(self.path, json.dumps({"fingerprint": self.fingerprint, "names": self.names,
                                            "start": self.start, "steps": self.steps}, indent=1))
        self.write_outputs()

    # -- outputs ---------------------------------------------------------------
    def write_outputs(self):
        n = self.names
        rows = []
        for s in self.steps:
            row = {"step": s["step"], "U_m_s": s["U"], "direction": s["direction"]}
            row.update({name: v for name, v in zip(n, s["q"])})
            row.update({"drag_N": s["drag"], "lift_N": s["lift"]})
            row.update({f"F_{name}": v for name, v in zip(n, s["forces"])})
            row.update({"branch": s["branch"], "snapped": int(s["snapped"]), "consistent": int(s["consistent"]),
                        "flowSolves": len(s["solves"]), "solverIterations": sum(x["iterations"] for x in s["solves"]),
                        "converged": int(s["converged"]), "wall_s": round(s["wall"], 2)})
            rows.append(row)
        if rows:
            self._csv("loop.csv", rows)
            solves = []
            for s in self.steps:
                for x in s["solves"]:
                    r = {"step": s["step"], "U_m_s": s["U"], "tag": x["tag"]}
                    r.update({f"shape_{name}": v for name, v in zip(n, x["q"])})
                    r.update({"drag_N": x["drag"], "lift_N": x["lift"], "iterations": x["iterations"],
                              "attempt": x["attempt"], "wall_s": round(x["wall"], 2)})
                    r.update({f"F_{name}": v for name, v in zip(n, x["forces"])})
                    solves.append(r)
            if solves:
                self._csv("solves.csv", solves)
        atomic_write(os.path.join(self.dir, "loop.json"), json.dumps(self.summary(), indent=2))
        self._pvd()

    def _csv(self, name, rows):
        path = os.path.join(self.dir, name)
        tmp = path + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp, path)

    def _pvd(self):
        entries = [f'    <DataSet timestep="{s["step"]}" file="shapes/{s["shape"]}"/>'
                   for s in self.steps if s.get("shape")]
        text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
        atomic_write(os.path.join(self.dir, "shapes.pvd"), text)

    def summary(self):
        snaps = [s for s in self.steps if s["snapped"]]
        up = [s for s in snaps if s["direction"] == "up"]
        down = [s for s in snaps if s["direction"] == "down"]

        def bracket(s):
            prev = [p for p in self.steps if p["step"] == s["step"] - 1]
            return [prev[0]["U"] if prev else 0.0, s["U"]]

        finished = bool(self.steps) and self.steps[-1]["direction"] == "down" and self.steps[-1]["U"] == 0.0
        return {
            "description": "quasi-static velocity loop; a snap velocity is the first velocity at which the "
                           "shell was found on the other branch (it lies in snapBracket: previous, this)",
            "snapThroughVelocity": up[0]["U"] if up else None,
            "snapThroughBracket": bracket(up[0]) if up else None,
            "snapBackVelocity": down[0]["U"] if down else None,
            "snapBackBracket": bracket(down[0]) if down else None,
            "snaps": [{"step": s["step"], "U": s["U"], "direction": s["direction"], "branch": s["branch"]}
                      for s in snaps],
            "finished": finished,
            "steps": len(self.steps),
            "flowSolves": sum(len(s["solves"]) for s in self.steps),
            "wall_s": round(sum(s["wall"] for s in self.steps), 1),
        }
