"""``tire-demo``: the main job. Start ``tire_node`` with the shipped four-wheel config, drive
it over ROS 2 with the report's pure lateral maneuver and record what it serves.

    tire-demo [--out DIR] [--fz N] [--duration S]

A rig publisher sends ``nav_msgs/Odometry`` wheel states for the four wheels at 100 Hz:
|V| = 16.6 m/s, slip angle 15 deg sin(2 pi t / 8), free rolling, the wheel centre lowered so
that the vertical deflection carries ``--fz`` (default 8000 N, the report's load). It records
``wheels/<w>/contact_wrench`` and writes ``DIR/demo_forces.csv`` (t, wheel, alpha, fx, fy, fz,
mx, my, mz) and ``DIR/demo_fy_mz_alpha.png`` (Fy and Mz against alpha, front left wheel,
with the steady-state Magic Formula beside it). Runs in real time (8 s) on the ROS domain
of ``ROS_DOMAIN_ID`` (default 42), discovery limited to this machine.
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import signal
import subprocess
import sys
import time

from .. import extras

DEG = math.pi / 180.0
V = 16.6


@extras.cli("tire-demo")
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tire-demo", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out/demo")
    ap.add_argument("--fz", type=float, default=8000.0, help="vertical load [N]")
    ap.add_argument("--duration", type=float, default=8.0, help="maneuver length [s]")
    args = ap.parse_args(argv)
    extras.require("tire-demo", "rclpy", "matplotlib")
    os.environ.setdefault("ROS_DOMAIN_ID", "42")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from .. import magic_formula as mf, tire_properties
    from . import cdr
    from ..kinematics import upright_wheel_state
    from ..maneuvers import report_alpha

    params = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
    coeffs = mf.Coefficients(params)
    re = mf.effective_rolling_radius(coeffs, args.fz, 0.0)
    height = params.UNLOADED_RADIUS - args.fz / params.VERTICAL_STIFFNESS
    wheels = {"front_left": (1.3, 0.8), "front_right": (1.3, -0.8),
              "rear_left": (-1.3, 0.8), "rear_right": (-1.3, -0.8)}
    os.makedirs(args.out, exist_ok=True)
    config = tire_properties.shipped_file("car4.yaml")
    node_proc = subprocess.Popen([sys.executable, "-m", "tire_model.ros.node", "--ros-args",
                                  "--params-file", config])
    rclpy.init()
    rig = rclpy.create_node("tire_demo_rig")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {w: rig.create_publisher(Odometry, f"wheels/{w}/state", qos) for w in wheels}
    rows, inputs = [], {}

    def on_wrench(w):
        def cb(m: WrenchStamped):
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            f, q = m.wrench.force, m.wrench.torque
            rows.append((t, w, f.x, f.y, f.z, q.x, q.y, q.z))
        return cb
    for w in wheels:
        rig.create_subscription(WrenchStamped, f"wheels/{w}/contact_wrench", on_wrench(w), qos)

    def state(w, t_rel, stamp_ns):
        alpha = report_alpha(t_rel, args.duration)
        x0, y0 = wheels[w]
        wheel = upright_wheel_state(V, alpha, 0.0, height, re, x0 + V * t_rel, y0)
        return cdr.encode_odometry(stamp_ns, "odom", w, *wheel), alpha

    try:
        deadline = time.monotonic() + 120      # a first start may compile the model
        while not all(p.get_subscription_count() for p in pubs.values()):
            if node_proc.poll() is not None or time.monotonic() > deadline:
                print("tire-demo: error: tire_node did not come up", file=sys.stderr)
                return 1
            rclpy.spin_once(rig, timeout_sec=0.05)
        time.sleep(0.5)   # let the node's subscriptions settle (discovery is two-sided)
        print(f"tire-demo: driving 4 wheels for {args.duration:g} s: |V| {V} m/s, alpha 15 deg "
              f"sine, Fz {args.fz:g} N", file=sys.stderr)
        start = time.monotonic()
        start_ns = rig.get_clock().now().nanoseconds
        k = 0
        while True:
            t_rel = k * 0.01
            if t_rel > args.duration + 1e-9:
                break
            while time.monotonic() < start + t_rel:
                rclpy.spin_once(rig, timeout_sec=max(0.0, start + t_rel - time.monotonic()))
            stamp = start_ns + int(round(t_rel * 1e9))
            for w in wheels:
                msg, alpha = state(w, t_rel, stamp)
                pubs[w].publish(msg)
            inputs[stamp] = alpha
            k += 1
        end = time.monotonic() + 0.3
        while time.monotonic() < end:
            rclpy.spin_once(rig, timeout_sec=0.02)
    finally:
        node_proc.send_signal(signal.SIGINT)
        try:
            code = node_proc.wait(15)
        except subprocess.TimeoutExpired:
            node_proc.kill()
            code = -9
        rig.destroy_node()
        rclpy.try_shutdown()
    if not rows:
        print("tire-demo: error: no wrench received from tire_node", file=sys.stderr)
        return 1
    # the slip angle that was in force at each output time (newest input not after it)
    stamps = sorted(inputs)
    import bisect
    csv_path = os.path.join(args.out, "demo_forces.csv")
    with open(csv_path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "wheel", "alpha", "fx", "fy", "fz", "mx", "my", "mz"])
        for t, wheel, *vals in sorted(rows):
            i = bisect.bisect_right(stamps, round(t * 1e9)) - 1
            if i < 0:
                continue
            w.writerow([f"{t - start_ns * 1e-9:.4f}", wheel, repr(inputs[stamps[i]]),
                        *(repr(v) for v in vals)])
    png = _plot(csv_path, os.path.join(args.out, "demo_fy_mz_alpha.png"), coeffs, args.fz)
    print(f"tire-demo: {len(rows)} wrenches received; wrote {csv_path} and {png}; "
          f"tire_node exit status {code}", file=sys.stderr)
    expected = len(wheels) * int(args.duration * 100)      # the node's 100 Hz, every wheel
    if len(rows) < 0.95 * expected:
        # a late tick runs the substeps it missed and publishes the last one's output: on a
        # loaded machine the figure then draws straight lines across the gaps
        print(f"tire-demo: warning: {len(rows)} of about {expected} wrenches: the node's timer "
              "fell behind (machine busy?); the figure joins the gaps with straight lines",
              file=sys.stderr)
    return 0 if code == 0 else 1


def _plot(csv_path, png_path, coeffs, fz):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .. import magic_formula as mf
    data = np.genfromtxt(csv_path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    fl = data[data["wheel"] == "front_left"]
    a = np.linspace(-15, 15, 121) * DEG
    ss = mf.evaluate_array(coeffs, fz, 0.0, a, 0.0, V * np.cos(a))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, ch, label in ((axes[0], "fy", "Fy [N]"), (axes[1], "mz", "Mz [N m]")):
        ax.plot(np.degrees(fl["alpha"]), fl[ch], label="tire_node over ROS 2 (transient)")
        ax.plot(np.degrees(a), getattr(ss, ch), "--", label="steady-state Magic Formula")
        ax.set_xlabel("slip angle alpha [deg]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"tire-demo: pure lateral slip, front_left, default_car.tir, Fz {fz:g} N "
                 "(ISO-W contact frame)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
    return png_path


if __name__ == "__main__":
    sys.exit(main())
