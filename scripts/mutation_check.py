#!/usr/bin/env python3
"""How strong is the test suite? Plant plausible one-line mistakes, one at a time, and count
how many the tests catch (issue 11).

Each mutant is applied to a scratch copy of the tree in /tmp (never to the working files),
then the tests run there:

1. the fast subset (everything but the ROS process tests, i.e. the files that start nodes
   through tests/ros_harness.py, the colcon install test and the slow maneuver tests:
   `-x -q`), then, if nothing failed, the slow maneuver tests;
2. only if that passes and the mutant sits in code the ROS tests exercise differently from
   the offline path (the message path, the output frames, the scheduling, the node's
   configuration, the wire codecs, the bulk replay, the node), the ROS tests, compiled
   (after the unmutated ROS tests passed once).
   Core-model mutants are not rerun there: the node tests compare the node with the offline
   TireGrid on the same code, so a model mistake changes both sides alike, and the golden
   bag is a regression record, not an independent truth (``--with-bag`` counts it anyway).

The first 51 mutants ("set A") were written before the tests of issue 11 step 3, the 14 of
"set B" after them, the 45 of "set C" (ids ``c-...``) in session 2 before that session's
tests, the 38 of "set D" (ids ``d-...``) in session 3 before that session's tests, the 40
of "set E" (ids ``e-...``) in session 4 before that session's tests (all
held out: what a careful engineer might plausibly get wrong, not tuned to
the tests); they are data, one table a set, in ``scripts/mutants.toml``. First run of the
51 (tests of 1e6d612): 48 caught (94.1 %); the three misses (INFLPRES for NOMPRES in My,
gamma for gamma^2 in My, the sign of the penetration rate) got tests afterwards, so they
are no longer held out. A mutant whose text no longer occurs exactly once (the code moved on) is
reported ``n/a`` and listed at the end: retarget it.

    .venv/bin/python scripts/mutation_check.py            # all mutants (~15-25 min, 2 cores)
    .venv/bin/python scripts/mutation_check.py -k frames  # a subset by id substring
    .venv/bin/python scripts/mutation_check.py --set D    # one held-out set (A .. E)
    .venv/bin/python scripts/mutation_check.py --list     # print the mutants
    .venv/bin/python scripts/mutation_check.py --mutants F.toml   # a table of one's own

Prints one line per mutant (caught / MISSED / n/a, which test caught it) and the caught rate.
The mutants run with NUMBA_DISABLE_JIT=1 (tire_model/jit.py: the very same source as plain
Python), so that no mutant waits for a compile; ``--jit`` compiles each one instead.
"""
from __future__ import annotations

import argparse
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared"))
# the ROS process tests: every test file that starts nodes through tests/ros_harness.py
# (found, not listed: a new ROS test file must not slip into the fast subset); the colcon
# build-and-install test is never run for a mutant (it checks packaging, minutes per run)
NEVER = ("tests/test_colcon_install.py",)


def _ros_tests(tree: str) -> list[str]:
    out = []
    for f in sorted(glob.glob(os.path.join(tree, "tests", "test_*.py"))):
        if "ros_harness" in open(f, encoding="utf-8").read():
            out.append(os.path.relpath(f, tree))
    return out
JIT = False   # --jit: compile every mutant (minutes each); default: the same source as Python
# the test files in the order they run: quick, independent-truth files first (the rest after)
FIRST = ("tests/test_low_load.py", "tests/test_rig_reversing.py", "tests/test_oracle_extended.py",
         "tests/test_reversing.py", "tests/test_physics_transient.py", "tests/test_hand_calcs.py",
         "tests/test_oracle.py")
SLOW = ("tests/test_transient.py::test_report_maneuvers_converge_in_dt",
        "tests/test_transient.py::test_standstill_with_noise_stays_bounded")
# compiled-vs-plain consistency: under a mutant its compiled subprocess may load callers
# cached from other, unchanged modules (numba's cache does not follow calls across files),
# so a disagreement there says nothing about the mistake: not run
NOT_RUN = ("tests/test_compiled.py::test_compiled_equals_plain_python",)
# regression records, not truths: equality with the golden bag (made by the code of its day),
# and the damaged-bag test, whose flipped bits land in other records when any output number
# changes (a "catch" there is the byte layout, not the mistake); run only with --with-bag
REGRESSION = ("tests/test_bag.py::test_golden_bag_regression",
              "tests/test_bag.py::test_readme_sequence_gives_no_false_alarm",
              "tests/test_cosim_replay.py::test_lockstep_replay_equals_the_golden_bag",
              # (bulk == per-message replay, then both == the golden bag to the bit: a core
              # mutant changes both replays alike, so only the golden equality can fail;
              # bulk-replay mutants are still seen by the hostile-bag comparison)
              "tests/test_bag_batch.py::test_batched_replay_equals_the_per_message_replay",
              "tests/test_bag_damage.py::test_damaged_bags_give_one_line_errors")

# The mutants, one table a held-out set: scripts/mutants.toml (id, file, original text that
# must occur exactly once, mistaken text). MUTANTS: (id, path, original, mistaken) in file
# order; SET_OF: id -> the set's name.
MUTANTS_FILE = os.path.join(ROOT, "scripts", "mutants.toml")


def _load_mutants(path: str = MUTANTS_FILE, files: dict | None = None):
    """Load a mutant table; ``files``: file keys already known (a private table may use the
    keys of scripts/mutants.toml and add its own)."""
    with open(path, "rb") as fh:
        doc = tomllib.load(fh)
    files, mutants, set_of = {**(files or {}), **doc.get("files", {})}, [], {}
    for name, rows in doc["sets"].items():
        for mid, f, old, new in rows:
            if mid in set_of:
                raise SystemExit(f"{path}: mutant id {mid!r} twice")
            mutants.append((mid, files[f], old, new))
            set_of[mid] = name
    return files, mutants, set_of


FILES, MUTANTS, SET_OF = _load_mutants()
# files whose mistakes the offline comparison cannot see: their surviving mutants also run
# the ROS tests (the grid's scheduling, the message path, the node's configuration, the
# wire codecs, the bulk replay, the node)
ROS_AFFECTED = tuple(FILES[k] for k in ("GR", "MS", "NC", "CD", "RB", "ND"))


def _set_of(mid: str) -> str:
    """The held-out set a mutant belongs to (A .. E: its table in mutants.toml)."""
    return SET_OF[mid]


def _copy_tree(dst: str) -> None:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split("\n")
    for f in filter(None, files):
        src = os.path.join(ROOT, f)
        if not os.path.isfile(src):
            continue
        os.makedirs(os.path.dirname(os.path.join(dst, f)), exist_ok=True)
        shutil.copy2(src, os.path.join(dst, f))


def _pytest(tree: str, args: list[str], timeout: float, jit: bool = False
            ) -> tuple[bool, str]:
    env = dict(os.environ, PYTHONPATH=tree, PYTHONDONTWRITEBYTECODE="1")
    if not (JIT or jit):
        env["NUMBA_DISABLE_JIT"] = "1"
    env.setdefault("ROS_DOMAIN_ID", "100")
    env.setdefault("TIRE_TEST_DOMAIN_BASE", env["ROS_DOMAIN_ID"])
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           "-o", "addopts=", *args]
    try:
        p = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, "timeout"
    failed = [ln.split(" ")[1] for ln in p.stdout.splitlines() if ln.startswith("FAILED ")
              or ln.startswith("ERROR ")]
    return p.returncode == 0, (failed[0] if failed else p.stdout.strip().splitlines()[-1:]
                               and p.stdout.strip().splitlines()[-1])


def _warm_up(tree: str, timeout: float) -> None:
    """Compile the tree's tyre step into its cache before nodes start (a cold cache costs a
    compilation inside each node's start-up wait)."""
    env = dict(os.environ, PYTHONPATH=tree, PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_DISABLE_JIT", None)
    subprocess.run([sys.executable, "-c", "from tire_model import batch; batch.warm_up()"],
                   cwd=tree, env=env, capture_output=True, timeout=timeout)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-k", default="", help="only mutants whose id contains one of these "
                    "comma-separated strings")
    ap.add_argument("--set", default="", help="only the held-out sets named (letters, e.g. C "
                    "or AB)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--mutants", default="", metavar="FILE",
                    help="read the mutants from FILE instead of scripts/mutants.toml (same "
                    "format; its [files] may use mutants.toml's keys): a set not yet "
                    "committed, or a test writer's own probes")
    ap.add_argument("--with-bag", action="store_true",
                    help="also run the ROS and bag tests for core-model mutants, and count "
                    "the regression records (golden bag, damaged-bag byte layout)")
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--jit", action="store_true",
                    help="run the mutants compiled by numba (default NUMBA_DISABLE_JIT=1: the "
                    "very same source as plain Python, no compile per mutant)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the check that the unmutated fast suite passes in the copy")
    a = ap.parse_args()
    global JIT, MUTANTS, SET_OF
    JIT = a.jit
    if a.mutants:
        _, MUTANTS, SET_OF = _load_mutants(os.path.abspath(a.mutants), FILES)
    keys = a.k.split(",")
    chosen = [m for m in MUTANTS if any(k in m[0] for k in keys)
              and (not a.set or _set_of(m[0]) in a.set.upper())]
    if a.list:
        for mid, f, old, new in chosen:
            n_old = open(os.path.join(ROOT, f), encoding="utf-8").read().count(old)
            mark = "" if n_old == 1 else f"  [n/a: text found {n_old} times]"
            print(f"{mid:22s} {f}: {old.strip()!r} -> {new.strip()!r}{mark}")
        return 0
    base = tempfile.mkdtemp(prefix="tire_mutants_")
    if os.path.isdir(SHARED):
        os.symlink(SHARED, os.path.join(base, "shared"))   # the tests read ../shared
    tree = os.path.join(base, "tree")
    _copy_tree(tree)
    rest = sorted(os.path.relpath(f, tree) for f in glob.glob(os.path.join(tree, "tests",
                                                                           "test_*.py")))
    ros_tests = [f for f in _ros_tests(tree) if f not in NEVER]
    rest = [f for f in rest if f not in ros_tests and f not in NEVER]
    order = [f for f in FIRST if f in rest] + [f for f in rest if f not in FIRST]
    skip = NOT_RUN + (() if a.with_bag else REGRESSION)
    fast = [*order, *(f"--deselect={t}" for t in SLOW + skip)]
    ros_args = [*ros_tests, *(f"--deselect={t}" for t in skip)]
    if not a.no_baseline:
        ok, why = _pytest(tree, fast, a.timeout)
        if not ok:
            print(f"the unmutated fast suite fails in the copy ({why}): fix that first")
            shutil.rmtree(base, ignore_errors=True)
            return 2
    caught = missed = na = 0
    per_set: dict[str, list[int]] = {}      # set name -> [caught, missed]
    not_applied: list[str] = []
    ros_base = None      # (ok, why) of the unmutated ROS tests, run when first needed
    t0 = time.time()
    for mid, rel, old, new in chosen:
        path = os.path.join(tree, rel)
        text = open(path, encoding="utf-8").read()
        if text.count(old) != 1:
            print(f"n/a     {mid:22s} (text found {text.count(old)} times: code changed)",
                  flush=True)
            na += 1
            not_applied.append(mid)
            continue
        stamp = os.stat(path).st_mtime_ns
        open(path, "w", encoding="utf-8").write(text.replace(old, new))
        # numba's cache keys a source by (mtime, size): give the mutant its own mtime (two
        # writes within a clock tick would share one and load the stale compiled original)
        # and the restored file its original one (its cached compile is valid again)
        os.utime(path, ns=(stamp + 7_000_000_000, stamp + 7_000_000_000))
        try:
            ok, why = _pytest(tree, fast, a.timeout)
            stage = "fast"
            if ok:
                ok, why = _pytest(tree, list(SLOW), a.timeout)
                stage = "slow"
            if ok and (rel in ROS_AFFECTED or rel.startswith("tire_model/ros/") or a.with_bag):
                # compiled (a node in plain Python at a 1 kHz substep falls behind, and a
                # timing failure would count as a catch); the unmutated ROS tests must
                # pass first, once, the same way
                if ros_base is None:
                    open(path, "w", encoding="utf-8").write(text)
                    os.utime(path, ns=(stamp, stamp))
                    _warm_up(tree, a.timeout)
                    ros_base = _pytest(tree, ros_args, a.timeout, jit=True)
                    print(f"(ROS tests unmutated, compiled: "
                          f"{'pass' if ros_base[0] else 'FAIL ' + ros_base[1]})", flush=True)
                    open(path, "w", encoding="utf-8").write(text.replace(old, new))
                    os.utime(path, ns=(stamp + 7_000_000_000, stamp + 7_000_000_000))
                if not ros_base[0]:
                    open(path, "w", encoding="utf-8").write(text)
                    shutil.rmtree(base, ignore_errors=True)
                    raise SystemExit("the unmutated ROS tests fail in the copy: fix that first")
                _warm_up(tree, a.timeout)
                ok, why = _pytest(tree, ros_args, a.timeout, jit=True)
                stage = "ros"
        finally:
            open(path, "w", encoding="utf-8").write(text)
            os.utime(path, ns=(stamp, stamp))
        tally = per_set.setdefault(_set_of(mid), [0, 0])
        if ok:
            missed += 1
            tally[1] += 1
            print(f"MISSED  {mid:22s} {rel}", flush=True)
        else:
            caught += 1
            tally[0] += 1
            print(f"caught  {mid:22s} by {why} ({stage})", flush=True)
    shutil.rmtree(base, ignore_errors=True)
    n = caught + missed
    print(f"\n{caught}/{n} mutants caught ({100.0 * caught / max(n, 1):.1f} %), {na} not "
          f"applicable, {time.time() - t0:.0f} s")
    for name, (c_, m_) in sorted(per_set.items()):
        print(f"  set {name}: {c_}/{c_ + m_} caught ({100.0 * c_ / max(c_ + m_, 1):.1f} %)")
    if not_applied:
        print(f"NOT APPLIED (retarget them): {', '.join(not_applied)}")
    return 0 if n and caught / n >= 0.95 and not not_applied else 1


if __name__ == "__main__":
    sys.exit(main())
