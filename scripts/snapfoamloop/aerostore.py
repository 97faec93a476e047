# SPDX-License-Identifier: GPL-3.0-or-later
"""The store of flow solves of a case: CASE/postProcessing/aeroStore/solves.json.

Every flow solve the continuation study (scripts/continuationStudy.py) runs
is kept here, keyed by the shape q, the mesh key and the velocity U, and
reused by later runs: a request already in the store is not solved again,
so a second run of the same study costs no new CFD. shellContinuation reads
the samples (c(q) = forces / lambda) to fit its model of the aerodynamic load.

    {"format": "snapfoam aeroStore 1", "checksum": sha256,
     "samples": [{"id", "q": [...], "U", "rho", "lambda", "forces": [...],
                  "drag", "lift", "meshKey", "kind", "reason", "cells",
                  "iterations", "wall", "converged", "mapped",
                  "unmapped": [outsidePlanform, farFromSurface],
                  "solvedAt": ISO 8601 UTC}]}

Units: q as constant/shellState (the kinematics coordinates), U m/s, rho
kg/m^3, lambda = 1/2 rho U^2 Pa, forces (generalised, in kinematics order),
drag and lift N (whole shell), wall s. The checksum is the SHA-256 of the
JSON of {"format", "samples"} with sorted keys (record.checksum, Python's
json.dumps default separators); a store whose checksum does not match is
refused naming the file, never silently dropped. Written atomically (a
temporary file, fsync, os.replace) after every solve.

Keys: two samples are the same solve when their mesh keys are equal, their
velocities agree to SAME_VELOCITY relative and their shapes to SAME_SHAPE
relative (max |q - q'| <= SAME_SHAPE max(|q|, |q'|), max norms, with an
absolute floor for q = 0): a request printed with fewer digits than it was
computed with still finds its solve.

The mesh key (mesh_key) is the SHA-256 over every input that changes a flow
result: the files of system/ but the study dictionaries (velocityLoop,
continuation, accuracy: the error budget, which only chooses settings) and the files the flow solve writes itself (decomposeParDict,
meshLevel, from np and the mesh level), of system/meshLevels/ only the level
chosen, every file of 0.orig/, the files of constant/ the flow solve copies
(foamrun.TEMPLATE_FILES: transportProperties, turbulence settings, and of
shellProperties only its geometry entries, SHELL_GEOMETRY_ENTRIES: a change of
stiffness or natural shape keeps the stored solves; never shellState, the
shape, which is the key's q), and the mesh level's name. Each file counts by what
OpenFOAM reads from it (dictionary_hash: its foamDictionary expansion, so comments
and macro spellings do not count), and the inputs only the moving-mesh solver reads
are left out (MOVING_MESH_ONLY: a stored solve is at a fixed shape)."""
import datetime
import glob
import hashlib
import json
import math
import os
import re
import subprocess

from . import foamdict, foamrun, record
from .config import sha256_file

FORMAT = "snapfoam aeroStore 1"
SAME_SHAPE = 1e-9          # relative: the same shape
SAME_VELOCITY = 1e-9       # relative: the same velocity
SHAPE_FLOOR = 1e-12        # absolute floor of the shape tolerance (q = 0)

# system/ entries that do not change a flow result: the studies' own
# dictionaries, and files the flow solve writes into its folder itself
# (foamrun.FlowSolver._prepare: decomposeParDict from np, meshLevel from the
# mesh level, which the key holds by name and content).
SYSTEM_EXCLUDED = ("velocityLoop", "continuation", "decomposeParDict", "meshLevel", "accuracy")
CONSTANT_EXCLUDED = ("shellState",)   # (foamrun.TEMPLATE_FILES does not copy it either)

# Inputs only the moving-mesh solver (apps/shellSimpleFoam) reads: a solve at a
# fixed shape (simpleFoam with shellForces, what the store holds) does not move
# the mesh, so they do not change its result.
MOVING_MESH_ONLY = ("system/shellCoupling", "0.orig/pointDisplacement", "constant/dynamicMeshDict")
MOVING_MESH_ONLY_ENTRIES = {"system/fvSolution": ("solvers/cellDisplacement",),
                            "system/fvSolution.safe": ("solvers/cellDisplacement",)}

SAMPLE_KEYS = ("id", "q", "U", "rho", "lambda", "forces", "drag", "lift", "meshKey", "kind", "reason", "cells",
               "iterations", "wall", "converged", "mapped", "unmapped", "solvedAt")


class StoreError(RuntimeError):
    """A store that cannot be trusted or written; the message names the file."""


def dynamic_pressure(rho, U):
    """lambda = 1/2 rho U^2 (Pa)."""
    return 0.5 * rho * U * U


def read_rho(case):
    """rhoInf of the shellForces function object in CASE/system/controlDict
    (the density its forces are in); DictError naming the file and entry.
    The function object's block is read on its own: the rest of a
    controlDict may use syntax foamdict does not read (lists of
    dictionaries in a sampling function object, say)."""
    path = os.path.join(case, "system", "controlDict")
    try:
        with open(path, encoding="utf-8") as f:
            text = foamdict._strip_comments(f.read())
    except OSError as e:
        raise foamdict.DictError(f"cannot read {path}: {e.strerror}") from None
    found = []
    for m in re.finditer(r"([A-Za-z_][\w.:-]*)\s*\{", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        try:
            d = foamdict.parse(text[m.end():i - 1], f"{path} {m.group(1)}")
        except foamdict.DictError:
            continue   # a block foamdict cannot read (not the function object's)
        if d.get("type") == "shellForces":
            found.append((m.group(1), d))
    if not found:
        raise foamdict.DictError(f"{path}: no function object of type shellForces (its rhoInf is the density "
                                 "of the stored forces)")
    if len(found) > 1:
        raise foamdict.DictError(f"{path}: several shellForces function objects "
                                 f"({', '.join(n for n, _ in found)}): the density is ambiguous")
    name, d = found[0]
    return foamdict.Entries(d, f"{path} functions/{name}").number("rhoInf", positive=True)


def dictionary_hash(case, rel):
    """SHA-256 of what OpenFOAM reads from CASE/rel: its expansion by
    foamDictionary -expand (comments and layout dropped; #include, #eval and
    $macros resolved; numbers at 17 digits), without the entries that only the
    moving-mesh solver reads; of the raw bytes ("raw:") when it is not a
    dictionary OpenFOAM can read. A comment or a macro spelling no longer
    changes the key; a changed value does."""
    full = os.path.join(case, rel)
    cmd = ["foamDictionary", "-case", case, "-precision", "17", "-expand"]
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    try:
        p = subprocess.run(cmd + [full], capture_output=True, text=True, env=env, timeout=60)
    except OSError as e:
        raise StoreError(f"cannot run foamDictionary for the mesh key of {full}: {e.strerror}") from None
    if p.returncode != 0:
        return "raw:" + sha256_file(full)
    # its first lines name the file read: not content
    text = "\n".join(line for line in p.stdout.splitlines() if not line.startswith("//")) + "\n"
    for entry in MOVING_MESH_ONLY_ENTRIES.get(rel, ()):
        # the expansion's layout is OpenFOAM's own: a sub-dictionary of a top-level
        # one is "    name\n    {\n ... \n    }" at four spaces
        parent, name = entry.split("/")
        block = re.compile(rf"(^{re.escape(parent)}\n\{{\n(?:.*\n)*?)    {re.escape(name)}\n    \{{\n(?:.*\n)*?    \}}\n",
                           re.M)
        text = block.sub(r"\1", text, count=1)
        if re.search(rf"^\s+{re.escape(name)}\b", text, re.M):
            raise StoreError(f"{full}: cannot leave {entry} out of the mesh key (its layout is not "
                             "foamDictionary's)")
    return "expanded:" + hashlib.sha256(text.encode()).hexdigest()


def mesh_key_inputs(case, mesh_level):
    """{input: sha256} of everything the mesh key covers (see the module's docstring)."""
    case = os.path.abspath(case)
    out = {"meshLevel": mesh_level}
    level = os.path.join(case, "system", "meshLevels", mesh_level)
    if "/" in mesh_level or not os.path.isfile(level):
        raise foamdict.DictError(f"mesh level '{mesh_level}': no file {level}")

    def files(folder, excluded=()):
        root = os.path.join(case, folder)
        for full in sorted(glob.glob(os.path.join(glob.escape(root), "**", "*"), recursive=True)):
            rel = os.path.relpath(full, root)
            if not os.path.isfile(full) or rel.split(os.sep)[0] in excluded or full.endswith(".tmp"):
                continue
            yield os.path.relpath(full, case), full

    for rel, full in files("system", SYSTEM_EXCLUDED + ("meshLevels",)):
        if rel not in MOVING_MESH_ONLY:
            out[rel] = dictionary_hash(case, rel)
    out[os.path.relpath(level, case)] = dictionary_hash(case, os.path.relpath(level, case))
    for rel, full in files("0.orig"):
        if rel not in MOVING_MESH_ONLY:
            out[rel] = dictionary_hash(case, rel)
    # constant/: what the flow solve copies from the case (foamrun.TEMPLATE_FILES;
    # a polyMesh or triSurface left in the case by hand is not used by it)
    for rel in foamrun.TEMPLATE_FILES:
        full = os.path.join(case, rel)
        if rel.startswith("constant/") and os.path.basename(rel) not in CONSTANT_EXCLUDED:
            if os.path.basename(rel) == "shellProperties" and os.path.isfile(full):
                out[rel] = shell_geometry_key(full)
            else:
                out[rel] = dictionary_hash(case, rel) if os.path.isfile(full) else "absent"
    return out


# The parts of constant/shellProperties that decide the surface the flow sees
# for a given q (and the generalised forces' meaning). The others (stiffness,
# naturalShape, membrane, equilibria) change the shell, not the flow around a
# shape: a stored solve stays valid for a stiffer or thicker shell, which is
# what lets a study be recomputed for changed shell parameters without CFD.
SHELL_GEOMETRY_ENTRIES = ("planform", "kinematics", "surface", "support", "clamp")


def shell_geometry_key(path):
    """SHA-256 of the geometry entries of a shellProperties; of the whole
    file when it cannot be parsed (never a key that is too lenient)."""
    try:
        d = foamdict.read(path)
    except (foamdict.DictError, OSError, ValueError):
        return sha256_file(path)
    part = {k: d.get(k) for k in SHELL_GEOMETRY_ENTRIES}
    return "geometry:" + hashlib.sha256(json.dumps(part, sort_keys=True, default=str).encode()).hexdigest()


def mesh_key(case, mesh_level):
    """SHA-256 (hex) of mesh_key_inputs: one value per flow set-up."""
    return hashlib.sha256(json.dumps(mesh_key_inputs(case, mesh_level), sort_keys=True).encode()).hexdigest()


def same_shape(a, b):
    if len(a) != len(b):
        return False
    size = max(max((abs(v) for v in a), default=0.0), max((abs(v) for v in b), default=0.0))
    tol = max(SAME_SHAPE * size, SHAPE_FLOOR)
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def same_velocity(a, b):
    return abs(a - b) <= SAME_VELOCITY * max(abs(a), abs(b))


def shape_distance(a, b):
    """Relative distance of two shapes (for the nearest solve to map from)."""
    size = max(max((abs(v) for v in a), default=0.0), max((abs(v) for v in b), default=0.0), SHAPE_FLOOR)
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b))) / size


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class Store:
    def __init__(self, case):
        self.case = os.path.abspath(case)
        self.dir = os.path.join(self.case, "postProcessing", "aeroStore")
        self.path = os.path.join(self.dir, "solves.json")
        self.samples = []

    # -- file ------------------------------------------------------------------
    def load(self):
        """Read the store if there is one (none: empty). StoreError naming the
        file when it is not valid JSON, not a store, or its checksum fails."""
        self.samples = []
        if not os.path.isfile(self.path):
            return self
        advice = f"move {self.path} away (its solves are then lost to the study) or repair it"
        try:
            with open(self.path) as f:
                data = json.load(f)
        except (ValueError, UnicodeDecodeError) as e:
            raise StoreError(f"{self.path} is corrupted or half-written (not valid JSON: {e}); {advice}") from None
        except OSError as e:
            raise StoreError(f"cannot read {self.path}: {e.strerror}") from None
        if not isinstance(data, dict) or not {"format", "checksum", "samples"} <= set(data):
            raise StoreError(f"{self.path} is not a flow-solve store (no format, checksum or samples); {advice}")
        if data["format"] != FORMAT:
            raise StoreError(f"{self.path}: format '{data['format']}', this driver reads '{FORMAT}'; {advice}")
        stored = data.pop("checksum")
        if stored != record.checksum(data):
            raise StoreError(f"{self.path}: checksum mismatch (the store was edited or corrupted); {advice}")
        samples = data["samples"]
        if not isinstance(samples, list):
            raise StoreError(f"{self.path}: 'samples' is not a list; {advice}")
        for i, s in enumerate(samples):
            missing = [k for k in ("id", "q", "U", "forces", "meshKey") if not isinstance(s, dict) or k not in s]
            if missing:
                raise StoreError(f"{self.path}: sample {i} has no {', '.join(missing)}; {advice}")
        self.samples = samples
        return self

    def save(self):
        """Atomically: a killed writer leaves the previous store whole."""
        payload = {"format": FORMAT, "samples": self.samples}
        payload["checksum"] = record.checksum(payload)
        os.makedirs(self.dir, exist_ok=True)
        try:
            record.atomic_write(self.path, json.dumps(payload, indent=1))
        except OSError as e:
            raise StoreError(f"cannot write {self.path}: {e.strerror}") from None

    # -- queries ---------------------------------------------------------------
    def find(self, q, U, key):
        """The stored sample of shape q, velocity U and mesh key `key`, or None."""
        for s in self.samples:
            if s["meshKey"] == key and same_velocity(float(s["U"]), float(U)) and same_shape(s["q"], q):
                return s
        return None

    def count(self, key):
        return sum(1 for s in self.samples if s["meshKey"] == key)

    def next_id(self):
        taken = {s["id"] for s in self.samples}
        n = len(self.samples) + 1
        while f"s{n:04d}" in taken:
            n += 1
        return f"s{n:04d}"

    def nearest(self, q, key, usable=lambda s: True):
        """The sample of mesh key `key` nearest to shape q among those for
        which usable(sample) holds, or None."""
        best = [s for s in self.samples if s["meshKey"] == key and len(s["q"]) == len(q) and usable(s)]
        return min(best, key=lambda s: shape_distance(s["q"], q), default=None)

    # -- adding ----------------------------------------------------------------
    def add(self, sample):
        """Append a sample (validated) and save the store."""
        missing = [k for k in SAMPLE_KEYS if k not in sample]
        if missing:
            raise ValueError(f"sample without {', '.join(missing)}")
        values = list(sample["q"]) + list(sample["forces"]) + [sample["U"], sample["lambda"], sample["drag"],
                                                                sample["lift"]]
        if not all(_finite(v) for v in values) or not sample["U"] > 0:
            raise ValueError(f"sample {sample['id']}: non-finite values or U <= 0")
        if self.find(sample["q"], sample["U"], sample["meshKey"]) is not None:
            raise ValueError(f"sample {sample['id']}: this shape, velocity and mesh key are already stored")
        self.samples.append(sample)
        try:
            self.save()
        except BaseException:
            self.samples.pop()   # what is in memory stays what is on disk
            raise
        return sample


def sample_from(result, sample_id, q, U, rho, key, kind, reason):
    """A store sample from a foamrun.FlowResult."""
    return {"id": sample_id, "q": [float(v) for v in q], "U": float(U), "rho": float(rho),
            "lambda": dynamic_pressure(rho, float(U)), "forces": list(result.forces),
            "drag": result.drag, "lift": result.lift, "meshKey": key, "kind": kind, "reason": reason,
            "cells": result.data.get("cells"), "iterations": result.iterations, "wall": round(result.wall, 3),
            "converged": result.converged, "mapped": result.mapped,
            "unmapped": [result.outside_planform, result.far_from_surface],
            "solvedAt": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
