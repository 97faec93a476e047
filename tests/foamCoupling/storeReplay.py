# SPDX-License-Identifier: GPL-3.0-or-later
"""What the store-replay tests (aileronStore, ansatz36Store) share: the failure
type and check, the command line (--work, --apps, --lib), running a tool that
must succeed, the store's mesh key held against the case's, and the frame that
turns a Failure into a message and exit 1."""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


class Failure(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Failure(what)


def arguments():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    return ap.parse_args()


def tool_environment(case, lib):
    """velocityLoopTest's tool environment, run in CASE."""
    from velocityLoopTest import tool_environment as coupled_tools
    return dict(coupled_tools(lib), PWD=case)


def run(args, cwd, env):
    """Runs a tool that must succeed; its output (stdout)."""
    check(os.access(args[0], os.X_OK), f"no tool {args[0]}")
    p = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    check(p.returncode == 0, f"{' '.join(args)} failed ({p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return p.stdout


def stored_mesh_key(case, store):
    """The mesh key of CASE (the driver's own code, from the case's files), which
    every sample of the store must carry: a change of the case that changes a flow
    result fails here, and the store must be made again."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    from snapfoamloop import aerostore
    key = aerostore.mesh_key(case, "coarse")
    with open(store) as f:
        keys = {s["meshKey"] for s in json.load(f)["samples"]}
    check(keys == {key}, f"the stored solves' mesh keys {sorted(keys)} are not the case's {key}: the case "
                         "changed what a flow solve gives since they were made")
    return key


def main_frame(name, main):
    try:
        main()
    except Failure as e:
        print(f"{name}: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
