"""``tire-bag record`` and ``play``: the parts of ``tire-bag`` that talk to a live ROS 2 graph."""
from __future__ import annotations

import importlib
import re
import signal
import sys
import time

from . import bag_files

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


def record(args) -> int:
    rclpy, stop = _ros()
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    node = rclpy.create_node("tire_bag_record")
    ts = bag_files.typestore()
    writer = bag_files._writer(args.out_bag, args.storage)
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


def play(args) -> int:
    rclpy, stop = _ros()
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    reader = bag_files._reader(args.in_bag)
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


