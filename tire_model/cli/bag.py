"""``tire-bag``: record, replay offline, play and compare rosbag2 bags of tire_node topics.

    tire-bag record OUT_BAG [--topics T ...] [--duration S] [--storage mcap|sqlite3]
    tire-bag replay IN_BAG --config YAML --out OUT_BAG [--storage ...] [--with-inputs]
    tire-bag play IN_BAG [--clock] [--rate X] [--topics T ...]
    tire-bag compare A B [--topics T ...] [--atol X] [--rtol X] [--allow-missing] [--plot PNG]
    tire-bag check BAG

Bags are ordinary rosbag2 (version 9, mcap by default with zstd chunks, or sqlite3) with
the Jazzy type hashes: ``ros2 bag info`` and ``ros2 bag play`` read them. ``replay`` and
``compare`` need no ROS; ``record`` and ``play`` talk to a running ROS 2 graph.
"""
from __future__ import annotations

import argparse
import importlib
import re
import signal
import sys
import time

from . import bag_io, config
from .tir_reader import TirError

NODE_TOPICS = re.compile(r"(^|/)wheels/[^/]+/(state|load|wrench|contact_wrench|slip)$")


def _msg_class(msgtype: str):
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def _ros():
    """rclpy with our own signal handling (SIGINT/SIGTERM stop the loop, not the context)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    stop = []
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    return rclpy, stop


def cmd_record(args) -> int:
    rclpy, stop = _ros()
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    node = rclpy.create_node("tire_bag_record")
    ts = bag_io.typestore()
    writer = bag_io._writer(args.out_bag, args.storage)
    # best effort matches reliable and best-effort publishers alike
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    subscribed, counts = {}, {}
    deadline = time.monotonic() + args.discovery
    end = None          # set once recording starts
    with writer:
        started = None
        while not stop and rclpy.ok():
            for topic, types in node.get_topic_names_and_types():
                if topic in subscribed:
                    continue
                wanted = topic in args.topics if args.topics else NODE_TOPICS.search(topic)
                if not wanted:
                    continue
                msgtype = types[0]
                try:
                    cls = _msg_class(msgtype)
                    conn = writer.add_connection(topic, msgtype, typestore=ts)
                except Exception as exc:
                    print(f"tire-bag record: skipping {topic} ({msgtype}): {exc}",
                          file=sys.stderr)
                    subscribed[topic] = None
                    continue

                def cb(raw, conn=conn, topic=topic):
                    writer.write(conn, time.time_ns(), raw)
                    counts[topic] = counts.get(topic, 0) + 1
                node.create_subscription(cls, topic, cb, qos, raw=True)
                subscribed[topic] = conn
                print(f"tire-bag record: {topic} [{msgtype}]", file=sys.stderr)
            if started is None and (any(subscribed.values()) or time.monotonic() > deadline):
                started = time.monotonic()
                end = None if args.duration is None else started + args.duration
            if end is not None and time.monotonic() > end:
                break
            rclpy.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()
    total = sum(counts.values())
    print(f"tire-bag record: {total} messages on {len(counts)} topics -> {args.out_bag}",
          file=sys.stderr)
    return 0 if subscribed else 1


def cmd_play(args) -> int:
    rclpy, stop = _ros()
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    reader = bag_io._reader(args.in_bag)
    conns = [c for c in reader.connections
             if (not args.topics or c.topic in args.topics) and c.topic != "/clock"]
    node = rclpy.create_node("tire_bag_play")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {c.topic: node.create_publisher(_msg_class(c.msgtype), c.topic, qos) for c in conns}
    clock = node.create_publisher(Clock, "/clock", qos) if args.clock else None
    deadline = time.monotonic() + args.discovery
    while time.monotonic() < deadline and not stop:   # give subscribers time to match
        if all(p.get_subscription_count() for p in pubs.values()):
            break
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.3)
    messages = sorted(reader.messages(connections=conns), key=lambda m: m[1])
    reader.close()
    if not messages:
        print(f"tire-bag play: {args.in_bag}: no messages to play", file=sys.stderr)
        return 1
    t0, start = messages[0][1], time.monotonic()
    last_time = None

    def publish_clock(t_ns):
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t_ns, 1_000_000_000)
        clock.publish(c)
    n = 0
    for conn, logtime, raw in messages:
        if stop:
            break
        wait = start + (logtime - t0) * 1e-9 / args.rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        if clock is not None and last_time is not None and logtime != last_time:
            # the clock reaches a time only after that time's messages went out one
            # playback step earlier: a node on /clock never steps past an unsent input
            publish_clock(last_time)
        pubs[conn.topic].publish(bytes(raw))
        last_time = logtime
        n += 1
    if clock is not None and last_time is not None and not stop:
        time.sleep(0.05)
        publish_clock(last_time)
        for _ in range(20):          # /clock is taken best effort: say the end twice
            time.sleep(0.05)
            publish_clock(last_time)
    node.destroy_node()
    rclpy.try_shutdown()
    print(f"tire-bag play: {n} messages from {args.in_bag}", file=sys.stderr)
    return 0


def cmd_replay(args) -> int:
    cfg = config.from_yaml(config_path(args.config))
    res = bag_io.replay(args.in_bag, cfg, args.out, args.storage, args.with_inputs,
                        progress=not args.quiet)
    speed = res["bag_seconds"] / res["seconds"] if res["seconds"] else float("inf")
    print(f"tire-bag replay: {res['inputs']} inputs ({res['rejected']} rejected), "
          f"{res['ticks']} ticks, {res['outputs']} outputs for {', '.join(res['wheels'])} -> "
          f"{args.out}; {res['bag_seconds']:.2f} s of data in {res['seconds']:.2f} s "
          f"({speed:.1f}x real time)", file=sys.stderr)
    return 0


def config_path(name: str) -> str:
    from . import parameters
    try:
        return parameters.find(name)
    except FileNotFoundError:
        raise config.ConfigError(f"{name}: no such config file, and no shipped one") from None


def cmd_compare(args) -> int:
    comp = bag_io.compare(args.a, args.b, args.topics, args.atol, args.rtol)
    print(f"{'topic':40s} {'field':28s} {'n':>6s} {'max |diff|':>12s} {'rms diff':>12s} "
          f"{'over tol':>8s}")
    for (topic, name), d in sorted(comp.fields.items()):
        if d.max_abs or d.violations or args.all:
            print(f"{topic:40s} {name:28s} {d.n:6d} {d.max_abs:12.4g} {d.rms:12.4g} "
                  f"{d.violations:8d}")
    for topic in sorted(comp.matched):
        print(f"{topic}: {comp.matched[topic]} matched, {len(comp.missing[topic])} only in A, "
              f"{len(comp.extra[topic])} only in B, {comp.text[topic]} text differences")
    if args.plot:
        path = bag_io.plot_worst(comp, args.a, args.b, args.plot)
        if path:
            print(f"tire-bag compare: wrote {path}", file=sys.stderr)
    bad = comp.regression(args.allow_missing)
    worst = max((d.max_abs for d in comp.fields.values()), default=0.0)
    print(f"tire-bag compare: {'REGRESSION' if bad else 'OK'} (largest difference {worst:.3g},"
          f" atol {args.atol:g}, rtol {args.rtol:g})")
    return 1 if bad else 0


def cmd_check(args) -> int:
    problems = bag_io.check(args.bag)
    for p in problems:
        print(f"tire-bag check: {args.bag}: {p}")
    if not problems:
        print(f"tire-bag check: {args.bag}: OK (rosbag2 version 9, Jazzy type hashes)")
    return 1 if problems else 0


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
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("play", help="publish a bag at its recorded timing")
    p.add_argument("in_bag")
    p.add_argument("--clock", action="store_true", help="publish /clock for use_sim_time")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--discovery", type=float, default=5.0,
                   help="seconds to wait for subscribers")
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
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("check", help="check a bag against the rosbag2 Jazzy format")
    p.add_argument("bag")
    p.set_defaults(func=cmd_check)
    args = ap.parse_args(argv)
    if getattr(args, "rate", 1.0) <= 0:
        ap.error("--rate must be positive")
    try:
        return args.func(args)
    except (bag_io.BagError, config.ConfigError, TirError) as exc:
        print(f"tire-bag {args.cmd}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
