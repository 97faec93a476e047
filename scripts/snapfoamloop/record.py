# SPDX-License-Identifier: GPL-3.0-or-later
"""The loop's record: every finished step, written atomically after each
one (a killed loop resumes at the first unfinished step and never recomputes
a finished one), and the outputs made from it: loop.csv, solves.csv,
loop.json, loop.png, shapes.pvd.

progress.json carries a SHA-256 checksum of its content and a per-file
fingerprint of the case's inputs (snapfoamloop/config.py INPUT_FILES): a
corrupted or hand-edited record, or a changed input, is refused on resume
with the reason and the file(s) named."""
import csv
import hashlib
import json
import os

FORMAT = 2


class RecordError(RuntimeError):
    pass


def atomic_write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def checksum(payload):
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


class Record:
    def __init__(self, out_dir, fingerprint, names, scheme, tools=None):
        self.dir = out_dir
        os.makedirs(os.path.join(out_dir, "shapes"), exist_ok=True)
        self.path = os.path.join(out_dir, "progress.json")
        self.fingerprint, self.names, self.scheme, self.tools = fingerprint, names, scheme, tools or {}
        self.steps, self.start = [], None
        self.extras = {}  # summary entries the driver adds (errorBars)
        self.probes = []  # adaptive schedule: snapped solves bisected away (snapfoamloop/schedule.py)
        self.warnings = []

    def load(self, changed_inputs):
        """Read progress.json if there is one; RecordError when it cannot be
        trusted or belongs to other inputs. changed_inputs(recorded, now) ->
        the names of the inputs that differ."""
        if not os.path.isfile(self.path):
            return
        advice = f"move {self.path} away or run with --fresh to start over"
        try:
            with open(self.path) as f:
                data = json.load(f)
        except (ValueError, UnicodeDecodeError) as e:
            raise RecordError(f"{self.path} is corrupted or half-written (not valid JSON: {e}); {advice}") from None
        if not isinstance(data, dict) or not {"checksum", "fingerprint", "steps", "names"} <= set(data):
            raise RecordError(f"{self.path} is not a record of this driver (no checksum, fingerprint, steps "
                              f"or names: written by an older driver or damaged); {advice}")
        stored = data.pop("checksum")
        if stored != checksum(data):
            raise RecordError(f"{self.path}: checksum mismatch (the record was edited or corrupted); {advice}")
        changed = changed_inputs(data["fingerprint"], self.fingerprint)
        if changed:
            raise RecordError(f"{self.path} was made with other inputs; changed since: {', '.join(changed)}; "
                              f"restore them, or run with --fresh to start over")
        if data.get("names") != self.names:
            raise RecordError(f"{self.path}: coordinates {data.get('names')} differ from {self.names}; {advice}")
        for tool, h in (data.get("tools") or {}).items():
            if self.tools.get(tool) not in (None, h):
                self.warnings.append(f"{tool} changed since the record was started (rebuilt?): the finished "
                                     "steps were computed with the previous build")
        self.steps, self.start = data["steps"], data.get("start")
        self.probes = data.get("probes", [])
        self.tools = data.get("tools") or self.tools

    def save(self):
        payload = {"format": FORMAT, "scheme": self.scheme, "fingerprint": self.fingerprint, "tools": self.tools,
                   "names": self.names, "start": self.start, "steps": self.steps}
        if self.probes:
            payload["probes"] = self.probes
        payload["checksum"] = checksum(payload)
        atomic_write(self.path, json.dumps(payload, indent=1))
        self.write_outputs()

    def unpromoted_probes(self):
        """The bisection's probes not accepted as a step: their solves count on their own."""
        return [p for p in self.probes if p.get("promotedToStep") is None]

    # -- outputs ---------------------------------------------------------------
    def write_outputs(self):
        n = self.names
        rows = []
        for s in self.steps:
            sp = s.get("spread")
            row = {"step": s["step"], "U_m_s": s["U"], "direction": s["direction"], "scheme": s["scheme"]}
            row.update({name: v for name, v in zip(n, s["q"])})
            row.update({"drag_N": s["drag"], "lift_N": s["lift"]})
            row.update({f"F_{name}": v for name, v in zip(n, s["forces"])})
            row.update({"drag_min_N": sp["drag"][0] if sp else "", "drag_max_N": sp["drag"][1] if sp else "",
                        "lift_min_N": sp["lift"][0] if sp else "", "lift_max_N": sp["lift"][1] if sp else ""})
            for j, name in enumerate(n):
                row[f"F_{name}_min"] = sp["forces"][j][0] if sp else ""
                row[f"F_{name}_max"] = sp["forces"][j][1] if sp else ""
            solves = s["solves"]
            outside = [x["outsidePlanform"] for x in solves if x.get("outsidePlanform") is not None]
            far = [x["farFromSurface"] for x in solves if x.get("farFromSurface") is not None]
            row.update({"branch": s["branch"], "snapped": int(s["snapped"]),
                        "snapPass": "" if s.get("snapPass") is None else s["snapPass"],
                        "consistent": int(s["consistent"]), "converged": int(s["converged"]),
                        "stalled": int(s["stalled"]), "fixedPointEnd": s["fixedPointEnd"],
                        "residual": "" if s["residual"] is None else s["residual"],
                        "flowSolves": len(solves), "solverIterations": sum(x["iterations"] for x in solves),
                        "mappedSolves": sum(1 for x in solves if x.get("mapped")),
                        "mapFieldsFailures": sum(1 for x in solves if "mapFields failed" in x.get("mapReason", "")),
                        # solves that failed once and were done again with the safe settings (foamrun)
                        "safeRetries": sum(1 for x in solves if x.get("attempt", 1) > 1),
                        "maxOutsidePlanform": max(outside) if outside else "",
                        "maxFarFromSurface": max(far) if far else "",
                        # how close a snap is (velocityLoop.Context.frozen_folds): empty where none
                        "frozenFoldAbove_m_s": "" if s.get("frozenFoldAbove") is None else s["frozenFoldAbove"],
                        "frozenFoldBelow_m_s": "" if s.get("frozenFoldBelow") is None else s["frozenFoldBelow"],
                        "wall_s": round(s["wall"], 2)})
            rows.append(row)
        if rows:
            self._csv("loop.csv", rows)
            solves = []
            # a promoted probe's solves are its step's; the others follow in their own rows
            for s in self.steps + self.unpromoted_probes():
                for x in s["solves"]:
                    r = {"step": s["step"], "U_m_s": s["U"], "scheme": s["scheme"], "tag": x["tag"],
                         "pass": x["pass"], "probe": "" if s.get("probe") is None else s["probe"]}
                    r.update({f"shape_{name}": v for name, v in zip(n, x["q"])})
                    r.update({"drag_N": x["drag"], "lift_N": x["lift"]})
                    r.update({f"F_{name}": v for name, v in zip(n, x["forces"])})
                    r.update({"residual": x.get("residual", ""), "snapped": int(x.get("snapped", False)),
                              "iterations": x["iterations"], "attempt": x["attempt"], "cells": x.get("cells", ""),
                              "mapped": int(x["mapped"]), "mapReason": x["mapReason"],
                              "outsidePlanform": "" if x["outsidePlanform"] is None else x["outsidePlanform"],
                              "farFromSurface": "" if x["farFromSurface"] is None else x["farFromSurface"],
                              "wall_s": round(x["wall"], 2)})
                    solves.append(r)
            if solves:
                self._csv("solves.csv", solves)
        atomic_write(os.path.join(self.dir, "loop.json"), json.dumps(self.summary(), indent=2))
        self._pvd()

    def _csv(self, name, rows):
        path = os.path.join(self.dir, name)
        tmp = path + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), restval="")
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

        unpromoted = self.unpromoted_probes()

        finished = bool(self.steps) and self.steps[-1]["direction"] == "down" and self.steps[-1]["U"] == 0.0
        return {
            "description": "quasi-static velocity loop; a snap velocity is the first velocity at which the "
                           "shell was found on the other branch (it lies in snapBracket: previous, this)",
            "scheme": self.scheme,
            "snapThroughVelocity": up[0]["U"] if up else None,
            "snapThroughBracket": bracket(up[0]) if up else None,
            "snapBackVelocity": down[0]["U"] if down else None,
            "snapBackBracket": bracket(down[0]) if down else None,
            "snaps": [{"step": s["step"], "U": s["U"], "direction": s["direction"], "branch": s["branch"],
                       "snapPass": s.get("snapPass")} for s in snaps],
            "converged": all(s["converged"] for s in self.steps),
            "notConverged": [{"step": s["step"], "U": s["U"], "direction": s["direction"], "converged": False,
                              "stalled": s["stalled"], "end": s["fixedPointEnd"], "residual": s["residual"],
                              "residuals": s.get("residuals"), "spread": s.get("spread")}
                             for s in self.steps if not s["converged"]],
            "finished": finished,
            "steps": len(self.steps),
            "probes": [{"probe": p["probe"], "U": p["U"], "direction": p["direction"], "afterStep": p["afterStep"],
                        "promotedToStep": p.get("promotedToStep")} for p in self.probes],
            "flowSolves": sum(len(s["solves"]) for s in self.steps + unpromoted),
            "mapFieldsFailures": sum(1 for s in self.steps + unpromoted for x in s["solves"]
                                     if "mapFields failed" in x.get("mapReason", "")),
            "safeRetries": sum(1 for s in self.steps + unpromoted for x in s["solves"] if x.get("attempt", 1) > 1),
            "wall_s": round(sum(s["wall"] for s in self.steps + unpromoted), 1),
            **self.extras,
        }
