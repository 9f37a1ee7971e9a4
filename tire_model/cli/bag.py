"""``tire-bag``: record, replay offline, play and compare rosbag2 bags of tire_node topics.

    tire-bag record OUT_BAG [--topics T ...] [--duration S] [--storage mcap|sqlite3]
    tire-bag replay IN_BAG --config YAML --out OUT_BAG [--storage ...] [--with-inputs]
    tire-bag play IN_BAG [--clock] [--rate X] [--topics T ...] [--wait-for NODE ...]
                  [--no-handshake]
    tire-bag compare A B [--topics T ...] [--atol X] [--rtol X] [--allow-missing] [--plot PNG]
    tire-bag check BAG
    tire-bag info BAG
    tire-bag reindex BAG

Bags are ordinary rosbag2 (version 9, mcap by default with zstd chunks, or sqlite3) with
the Jazzy type hashes: ``ros2 bag info`` and ``ros2 bag play`` read them. ``replay`` and
``compare`` need no ROS; ``record`` and ``play`` talk to a running ROS 2 graph.
"""
from __future__ import annotations

import argparse
import sys

from .. import extras, node_config
from ..ros import bag_files, bag_storage
from ..tir_reader import TirError


def cmd_record(args) -> int:
    from ..ros import bag_live      # rclpy only for the commands that need a ROS graph
    return bag_live.record(args)


def cmd_play(args) -> int:
    from ..ros import bag_live
    return bag_live.play(args)


def cmd_replay(args) -> int:
    cfg = node_config.from_yaml(config_path(args.config))
    res = bag_files.replay(args.in_bag, cfg, args.out, args.storage, args.with_inputs,
                           progress=not args.quiet)
    speed = res["bag_seconds"] / res["seconds"] if res["seconds"] else float("inf")
    skipped = res["rejected"]
    why = "; ".join(f"{w}: " + ", ".join(f"{n} {kind}" for kind, n in sorted(kinds.items()))
                    for w, kinds in sorted(res.get("rejected_by_kind", {}).items()))
    if skipped and args.strict:
        import shutil
        shutil.rmtree(args.out, ignore_errors=True)
        raise bag_files.BagError(f"{args.in_bag}: {skipped} of {res['inputs']} input messages "
                                 f"would be skipped ({why}); nothing written (--strict)")
    print(f"tire-bag replay: {res['inputs']} inputs ({skipped} skipped), "
          f"{res['ticks']} ticks, {res['outputs']} outputs for {', '.join(res['wheels'])} -> "
          f"{args.out}; {res['bag_seconds']:.2f} s of data in {res['seconds']:.2f} s "
          f"({speed:.1f}x real time)", file=sys.stderr)
    if skipped:
        print(f"tire-bag replay: WARNING: {args.in_bag}: {skipped} input messages skipped, as "
              f"tire_node would reject them ({why}); --strict makes this an error",
              file=sys.stderr)
    return 0


def config_path(name: str) -> str:
    from .. import tire_properties
    try:
        return tire_properties.find(name)
    except FileNotFoundError:
        raise node_config.ConfigError(f"{name}: no such config file, and no shipped one") from None


def cmd_compare(args) -> int:
    comp = bag_files.compare(args.a, args.b, args.topics, args.atol, args.rtol,
                             progress=not args.quiet)
    print(f"compared {len(comp.compared)} topics: {', '.join(comp.compared) or 'none'}")
    for label, names in (("A", comp.only_a), ("B", comp.only_b)):
        rest = [t for t in names if t not in comp.missing_topics]
        if rest:
            print(f"not compared, only in {label}: {', '.join(rest)}")
    for topic in comp.missing_topics:
        where = "A" if topic in comp.only_b else "B" if topic in comp.only_a else "A or B"
        print(f"{topic}: MISSING from {where}")
    print(f"{'topic':40s} {'field':28s} {'n':>6s} {'max |diff|':>12s} {'rms diff':>12s} "
          f"{'over tol':>8s}")
    for (topic, name), d in sorted(comp.fields.items()):
        if d.max_abs or d.violations or args.all:
            print(f"{topic:40s} {name:28s} {d.n:6d} {d.max_abs:12.4g} {d.rms:12.4g} "
                  f"{d.violations:8d}")
    for topic in comp.compared:
        print(f"{topic}: {comp.matched[topic]} matched, {len(comp.missing[topic])} only in A, "
              f"{len(comp.extra[topic])} only in B, {comp.text[topic]} text differences")
    if args.plot:
        path = bag_files.plot_worst(comp, args.a, args.b, args.plot)
        if path:
            print(f"tire-bag compare: wrote {path}", file=sys.stderr)
    bad = comp.regression(args.allow_missing)
    worst = max((d.max_abs for d in comp.fields.values()), default=0.0)
    if bad:
        failing = sorted({f"{t} {n}" for (t, n), d in comp.fields.items() if d.violations})
        failing += [f"{t} (text)" for t, n in comp.text.items() if n]
        failing += [f"{t} ({len(comp.missing[t]) + len(comp.extra[t])} unmatched)"
                    for t in comp.compared if not args.allow_missing and
                    (comp.missing[t] or comp.extra[t])]
        failing += [f"{t} (missing topic)" for t in comp.missing_topics]
        shown = "; ".join(failing[:8]) + (f"; and {len(failing) - 8} more"
                                          if len(failing) > 8 else "")
        print(f"tire-bag compare: REGRESSION in {shown} (largest difference {worst:.3g}, "
              f"atol {args.atol:g}, rtol {args.rtol:g})")
    else:
        print(f"tire-bag compare: OK, {sum(comp.matched.values())} messages on "
              f"{len(comp.compared)} topics (largest difference {worst:.3g}, atol "
              f"{args.atol:g}, rtol {args.rtol:g})")
    return 1 if bad else 0


def cmd_reindex(args) -> int:
    res = bag_storage.reindex(args.bag)
    for p in res["problems"]:
        print(f"tire-bag reindex: {args.bag}: {p}", file=sys.stderr)
    kept = f"; the original file kept as {res['kept_original']}" if res["kept_original"] else ""
    print(f"tire-bag reindex: {args.bag}: {res['messages']} messages on {res['topics']} topics"
          f" -> metadata.yaml{kept}", file=sys.stderr)
    return 0


def cmd_info(args) -> int:
    print(bag_files.info(args.bag))
    return 0


def cmd_check(args) -> int:
    problems = bag_files.check(args.bag, progress=not args.quiet)
    for p in problems:
        print(f"tire-bag check: {args.bag}: {p}")
    if not problems:
        print(f"tire-bag check: {args.bag}: OK (rosbag2 version 9, Jazzy type hashes)")
    return 2 if problems else 0


# the optional modules each command imports (README "Dependencies")
NEEDS = {"record": ("rclpy", "rosbags"), "play": ("rclpy", "rosbags"),
         "replay": ("yaml", "rosbags"), "compare": ("rosbags",), "check": ("rosbags", "yaml"),
         "info": ("rosbags", "yaml"), "reindex": ("rosbags", "yaml")}


@extras.cli("tire-bag")
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tire-bag", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("record", help="record the node's topics (or --topics) into a bag")
    p.add_argument("out_bag")
    p.add_argument("--topics", nargs="+", help="exact topic names (default: the node's "
                   "wheels/<w>/state|load|wrench|contact_wrench|slip topics)")
    p.add_argument("--duration", type=float, help="seconds to record (default: until SIGINT)")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    p.add_argument("--discovery", type=float, default=2.0, help="seconds to wait for topics")
    p.set_defaults(func=cmd_record)
    p = sub.add_parser("replay", help="run the model offline over a bag's wheel states")
    p.add_argument("in_bag")
    p.add_argument("--config", default="car4.yaml", help="the node's parameter YAML")
    p.add_argument("--out", required=True, help="bag to write")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    p.add_argument("--with-inputs", action="store_true", help="copy the inputs too")
    p.add_argument("--strict", action="store_true",
                   help="an input message the node would reject is an error (exit 2)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("play", help="publish a bag at its recorded timing")
    p.add_argument("in_bag")
    p.add_argument("--clock", action="store_true", help="publish /clock for use_sim_time")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    p.add_argument("--clock-lead", type=float, default=0.1, metavar="S",
                   help="with --clock: messages go out S seconds of bag time before /clock "
                   "reaches their log time (default 0.1)")
    p.add_argument("--no-handshake", action="store_true",
                   help="with --clock: do not wait for the node's outputs of a clock step "
                   "before the next (the node may fall behind and take inputs late)")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--wait-for", nargs="+", default=["tire_node"], metavar="NODE",
                   help="nodes whose subscriptions must be matched before playing (name, or "
                   "/namespace/name; default: tire_node)")
    p.add_argument("--no-wait", action="store_true",
                   help="play without waiting for any named node")
    p.add_argument("--discovery", type=float, default=10.0,
                   help="seconds to wait for the subscribers, then fail (exit 2)")
    p.set_defaults(func=cmd_play)
    p = sub.add_parser("compare", help="compare two bags message by message")
    p.add_argument("a", help="reference bag")
    p.add_argument("b", help="bag under test")
    p.add_argument("--topics", nargs="+")
    p.add_argument("--atol", type=float, default=1e-9)
    p.add_argument("--rtol", type=float, default=1e-9)
    p.add_argument("--allow-missing", action="store_true",
                   help="messages present in one bag only are not a regression")
    p.add_argument("--all", action="store_true", help="list fields without differences too")
    p.add_argument("--plot", help="PNG overlay of the worst channel")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("check", help="check a bag against the rosbag2 Jazzy format")
    p.add_argument("bag")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("info", help="what a bag holds, like `ros2 bag info`")
    p.add_argument("bag")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("reindex", help="rebuild metadata.yaml from the storage file (after a "
                       "crash), like `ros2 bag reindex`")
    p.add_argument("bag")
    p.set_defaults(func=cmd_reindex)
    args = ap.parse_args(argv)
    if getattr(args, "rate", 1.0) <= 0:
        ap.error("--rate must be positive")
    extras.require(f"tire-bag {args.cmd}", *NEEDS.get(args.cmd, ("rosbags", "yaml")),
                   *(("matplotlib",) if getattr(args, "plot", None) else ()))
    try:
        return args.func(args)
    except (bag_files.BagError, node_config.ConfigError, TirError) as exc:
        print(f"tire-bag {args.cmd}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
