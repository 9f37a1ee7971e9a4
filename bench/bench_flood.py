#!/usr/bin/env python3
"""tire_node under an input flood: does the output rate hold?

    .venv/bin/python bench/bench_flood.py [--seconds 5] [--flood-hz 10000] [--rate 1000]

The node serves 4 wheels at ``--rate`` (substep 1/rate). This process publishes the valid
4-wheel stream at ``--rate`` and counts the wrenches of front_left per second; a second
process floods every wheel's state topic with ``--flood-hz`` valid-looking states (stamped
with the wall clock, as a misconfigured simulator would). Printed: the wrench rate without
and with the flood (their ratio is the figure: the target is >= 0.9), the longest gap
between wrenches, and what the node's /diagnostics counted. Compare within one run: the
machine is shared.
"""
import argparse
import os
import subprocess
import sys
import time

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ["ROS_DOMAIN_ID"] = os.environ.get("BENCH_DOMAIN", "78")

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from tire_model.kinematics import upright_wheel_state  # noqa: E402
from tire_model.ros import cdr  # noqa: E402

WHEELS = ["front_left", "front_right", "rear_left", "rear_right"]
FLOOD = r"""
import os, sys, time
import rclpy
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from tire_model.kinematics import upright_wheel_state
from tire_model.ros import cdr
hz, seconds = float(sys.argv[1]), float(sys.argv[2])
rclpy.init()
n = rclpy.create_node("flood")
qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
wheels = %r
pubs = [n.create_publisher(Odometry, f"wheels/{w}/state", qos) for w in wheels]
state = upright_wheel_state(15.0, 0.02, 0.0, 0.30, 0.305)
time.sleep(2.0)                  # discovery
end = time.monotonic() + seconds
sent, k, start = 0, 0, time.monotonic()
while time.monotonic() < end:
    now = time.time_ns()
    for w, p in zip(wheels, pubs):
        p.publish(cdr.encode_odometry(now, "odom", w, *state))
    sent += len(pubs)
    k += 1
    ahead = start + k / hz - time.monotonic()
    if ahead > 0:
        time.sleep(ahead)
print(sent / seconds, flush=True)
""" % (WHEELS,)


def run(args):
    node = subprocess.Popen(
        [sys.executable, "-m", "tire_model.ros.node", "--ros-args", "-p",
         f"rate_hz:={args.rate:.1f}", "-p", f"substep_s:={1.0 / args.rate:.9f}",
         "--log-level", "error"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    n = rclpy.create_node("bench_flood")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {w: n.create_publisher(Odometry, f"wheels/{w}/state", qos) for w in WHEELS}
    got = []
    n.create_subscription(WrenchStamped, "wheels/front_left/wrench",
                          lambda m: got.append(time.monotonic()), qos, raw=True)
    diags = []
    n.create_subscription(DiagnosticArray, "/diagnostics", diags.append, qos)
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor()
    ex.add_node(n)
    deadline = time.monotonic() + 30
    while not all(p.get_subscription_count() for p in pubs.values()):
        ex.spin_once(timeout_sec=0.05)
        if time.monotonic() > deadline:
            raise SystemExit("tire_node did not come up")
    state = upright_wheel_state(15.0, 0.02, 0.0, 0.30, 0.305)

    def drive(seconds):
        start = time.monotonic()
        k = 0
        while time.monotonic() < start + seconds:
            now = time.time_ns()
            for w in WHEELS:
                pubs[w].publish(cdr.encode_odometry(now, "odom", w, *state))
            k += 1
            while time.monotonic() < start + k / args.rate:
                ex.spin_once(timeout_sec=0)
        return start, time.monotonic()

    drive(1.0)                                       # warm up
    got.clear()
    a0, a1 = drive(args.seconds)
    normal = [t for t in got if a0 <= t <= a1]
    flood = subprocess.Popen([sys.executable, "-c", FLOOD, str(args.flood_hz),
                              str(args.seconds + 1.0)], stdout=subprocess.PIPE, text=True)
    drive(2.5)                                       # its discovery, then 0.5 s flooding
    got.clear()
    b0, b1 = drive(args.seconds - 0.5)
    flooded = [t for t in got if b0 <= t <= b1]
    flood_rate = float(flood.communicate(timeout=30)[0].strip() or 0.0)
    for _ in range(150):
        ex.spin_once(timeout_sec=0.01)
    node.terminate()
    node.wait(10)
    vals = {}
    for arr in diags:
        for st in arr.status:
            if st.name == "tire_model: front_left":
                vals = {kv.key: kv.value for kv in st.values}
    rclpy.try_shutdown()

    def gap(ts):
        return max((b - a for a, b in zip(ts, ts[1:])), default=float("inf"))
    r_normal = len(normal) / (a1 - a0)
    r_flood = len(flooded) / (b1 - b0)
    print(f"tire_node, 4 wheels at {args.rate:g} Hz; flood {args.flood_hz:g} Hz per wheel "
          f"(sent {flood_rate:.0f} msg/s in all)")
    print(f"  wrench/s without flood {r_normal:7.0f}   longest gap {1e3 * gap(normal):6.1f} ms")
    print(f"  wrench/s with flood    {r_flood:7.0f}   longest gap {1e3 * gap(flooded):6.1f} ms")
    print(f"  ratio {r_flood / max(r_normal, 1e-9):.3f} (target >= 0.9)")
    print(f"  node's diagnostics, front_left: received {vals.get('received')}, superseded "
          f"{vals.get('superseded')}, dropped {vals.get('dropped')}, model steps "
          f"{vals.get('model_steps')}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--flood-hz", type=float, default=10000.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    run(ap.parse_args())
