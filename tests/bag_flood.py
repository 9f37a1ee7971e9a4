"""A publisher for the recording tests and bench/bench_record.py (run as a script).

    python -m tests.bag_flood STAMPS_FILE --topics N --rate HZ --duration S [--reliable]
                              [--depth N] [--go FILE] [--progress N]

Publishes ``nav_msgs/Odometry`` wheel states on ``/wheels/w<i>/state`` (i < N) at HZ each,
stamped with the wall clock, and on exit (SIGINT/SIGTERM or the end) writes every stamp it
published, one per line, to STAMPS_FILE: the truth a recording is checked against.

It starts once every publisher is matched and, with ``--go FILE``, once FILE exists (a test
creates it when the recorder says it is recording: a message sent before the recorder's own
subscription matched this publisher is not one it can be asked to keep). With
``--progress N`` it prints ``flood: sent COUNT STAMP`` after every N rounds (COUNT messages
sent so far, STAMP the newest one's): a test drives a premise such as "so many messages
went out while the recorder was stopped" by these counts, not by sleeping and hoping.
"""
import argparse
import os
import signal
import sys
import time


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("stamps")
    ap.add_argument("--topics", type=int, default=4)
    ap.add_argument("--wheels", help="comma-separated wheel names (topic wheels/<w>/state, "
                    "child_frame_id <w>) instead of w0, w1, ...")
    ap.add_argument("--rate", type=float, default=400.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--reliable", action="store_true")
    ap.add_argument("--wait-subscribers", type=int, default=1)
    ap.add_argument("--depth", type=int, default=1000, help="the publishers' KEEP_LAST depth")
    ap.add_argument("--go", help="start publishing only once this file exists")
    ap.add_argument("--progress", type=int, default=0,
                    help="print 'flood: sent COUNT STAMP' every this many rounds")
    args = ap.parse_args()
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from tire_model.ros import cdr
    stop = []
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    from nav_msgs.msg import Odometry
    node = rclpy.create_node("bag_flood")
    qos = QoSProfile(depth=args.depth, reliability=ReliabilityPolicy.RELIABLE if args.reliable
                     else ReliabilityPolicy.BEST_EFFORT)
    names = args.wheels.split(",") if args.wheels else [f"w{i}" for i in range(args.topics)]
    pubs = [node.create_publisher(Odometry, f"/wheels/{w}/state", qos) for w in names]
    deadline = time.monotonic() + (120 if args.go else 30)   # a hang guard
    while not stop and time.monotonic() < deadline and (
            min(p.get_subscription_count() for p in pubs) < args.wait_subscribers
            or (args.go and not os.path.exists(args.go))):
        rclpy.spin_once(node, timeout_sec=0.01)
    print("flood: publishing", flush=True)
    period = 1.0 / args.rate
    stamps = []
    start = time.monotonic()
    k = 0
    pos, quat, lin, ang = (0.0, 0.0, 0.3), (0.0, 0.0, 0.0, 1.0), (10.0, 0.0, 0.0), (0.0, 30.0, 0.0)
    while not stop and time.monotonic() - start < args.duration:
        wait = start + k * period - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        for i, p in enumerate(pubs):
            stamp = time.time_ns()
            p.publish(cdr.encode_odometry(stamp, "odom", names[i], pos, quat, lin, ang))
            stamps.append(stamp)
        k += 1
        if args.progress and k % args.progress == 0:
            print(f"flood: sent {len(stamps)} {stamps[-1]}", flush=True)
    with open(args.stamps, "w") as fh:
        fh.write("\n".join(map(str, stamps)))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
