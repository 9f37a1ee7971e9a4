#!/usr/bin/env python3
"""The cost of one tick of tire_node's timer, in process: what the executor runs each period.

    .venv/bin/python bench/bench_tick.py [--trees DIR ...] [--rounds 6] [--ticks 400]
                                         [--rate 1000] [--wheels 4]

A TireNode (default four wheels, ``--rate`` Hz, substep 1 ms, wall clock) is built in this
process and never spun; before each tick every wheel gets a fresh wheel state stamped now (as
the polled subscriptions would hand it over), then the node's timer callback
(``node.timer.callback``) runs once, and the next tick waits for the next period. Outputs go
to null publishers: the model, the message path and the tick's own bookkeeping are measured,
not DDS. Printed: the median and 10th percentile of a tick [us].

With ``--trees A B ...`` each round runs one child process per tree (PYTHONPATH=tree, e.g. a
``git archive`` of another commit), alternating, and prints each tree's median of the rounds'
medians and its ratio to the first tree: compare commits in one run on a noisy machine.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time


def measure(ticks: int, rate: float, wheels: int) -> dict:
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter import Parameter

    from tire_model.kinematics import upright_wheel_state
    from tire_model.ros import cdr
    from tire_model.ros.node import TireNode
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get("ROS_DOMAIN_ID", "0")))
    names = ["front_left", "front_right", "rear_left", "rear_right"][:wheels] if wheels <= 4 \
        else [f"w{i}" for i in range(wheels)]
    node = TireNode(context=ctx, namespace=f"/bench_tick_{os.getpid()}", parameter_overrides=[
        Parameter("rate_hz", value=rate), Parameter("wheels", value=names)])

    class Null:
        def publish(self, raw):
            pass
    node.pub = {w: {k: Null() for k in ("wrench", "contact_wrench", "slip")} for w in names}
    st = upright_wheel_state(15.0, math.radians(1.0), 0.0, 0.3, 0.305, 0.0, 0.8)
    callback, period = node.timer.callback, int(1e9 / rate)
    times = []
    for k in range(ticks + ticks // 4):
        now = time.time_ns()
        for w in names:
            node.path.on_state(w, cdr.encode_odometry(now, "odom", w, *st), now)
        t0 = time.perf_counter()
        callback()
        if k >= ticks // 4:                  # the first quarter warms up
            times.append(time.perf_counter() - t0)
        while time.time_ns() < now + period:
            pass
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    times.sort()
    return {"median_us": times[len(times) // 2] * 1e6, "p10_us": times[len(times) // 10] * 1e6,
            "callback": getattr(callback, "__name__", str(callback))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trees", nargs="+", help="source trees to compare (PYTHONPATH each)")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--ticks", type=int, default=400)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--wheels", type=int, default=4)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child or not args.trees:
        res = measure(args.ticks, args.rate, args.wheels)
        print(json.dumps(res) if args.child else
              f"tick ({res['callback']}): median {res['median_us']:.1f} us, "
              f"p10 {res['p10_us']:.1f} us")
        return 0
    got = {t: [] for t in args.trees}
    for r in range(args.rounds):
        for tree in args.trees:
            env = dict(os.environ, PYTHONPATH=os.path.abspath(tree))
            out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child",
                                  "--ticks", str(args.ticks), "--rate", str(args.rate),
                                  "--wheels", str(args.wheels)], env=env, cwd=tree,
                                 capture_output=True, text=True, check=True).stdout
            got[tree].append(json.loads(out.strip().splitlines()[-1]))
    base = None
    with open("/proc/loadavg") as fh:
        load = fh.read().split()[0]
    print(f"{args.rounds} rounds x {args.ticks} ticks, {args.wheels} wheels at {args.rate:g} Hz "
          f"(loadavg {load}; compare within this run only)")
    for tree, runs in got.items():
        med = statistics.median(x["median_us"] for x in runs)
        p10 = statistics.median(x["p10_us"] for x in runs)
        base = base or (med, p10)
        print(f"{tree}: tick median {med:.1f} us (x{med / base[0]:.3f}), "
              f"p10 {p10:.1f} us (x{p10 / base[1]:.3f}), callback {runs[0]['callback']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
