#!/usr/bin/env python3
"""Closed-loop co-simulation speed: a vehicle model (examples/vehicle_cosim.py, this process)
against tire_node (its own process), 4 wheels, 1 ms steps.

    .venv/bin/python bench/bench_cosim.py [--seconds 3] [--modes lockstep timer echo inproc]
                                          [--profile-node out/node.prof]

Printed per mode: real-time factor (simulated / wall time) and the round trip per step
(publish the 4 wheel states -> the 4 wrenches of that stamp received), p50 and p99 [ms].

- ``lockstep``: ``mode:=lockstep`` (README "Co-simulation"); no /clock.
- ``timer``: the old way: ``use_sim_time``, ``step_on_input``, the client publishes /clock
  (before the states, except at the timer's ticks, rate_hz 1.0, where after) -- the order
  rules the issue lists; its first step is primed.
- ``echo``: a bare rclpy node answering each wheel state with a wrench at once (same
  executor, raw messages): the DDS + rclpy floor of the loop, no tyre model.
- ``inproc``: the node's message path in this process (no ROS): the model's share.

Also printed: the client's own share (vehicle model + encode/decode), and where the node
spends its time if ``--profile-node`` is given (cProfile of the lock-step node). The
machine is shared and noisy: compare the modes within one run.
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ["ROS_DOMAIN_ID"] = os.environ.get("BENCH_DOMAIN", os.environ.get("ROS_DOMAIN_ID",
                                                                           "78"))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "examples"))     # the example, as a user copies it
import vehicle_cosim as vc  # noqa: E402

from tire_model import node_config, tire_properties  # noqa: E402
from tire_model.node_config import NodeConfig  # noqa: E402
from tire_model.ros import cdr  # noqa: E402

ECHO = """
import signal, sys
import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
sys.path.insert(0, {root!r})
from tire_model.ros import cdr
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
stop = []
signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
n = rclpy.create_node('tire_node')
qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
for w in {wheels!r}:
    pub = n.create_publisher(WrenchStamped, f'wheels/{{w}}/wrench', qos)
    def cb(raw, w=w, pub=pub):
        stamp = cdr.decode_odometry(raw)[0]
        pub.publish(cdr.encode_wrench_stamped(stamp, w, (0.0, 0.0, 4000.0), (0.0, 0.0, 0.0)))
    n.create_subscription(Odometry, f'wheels/{{w}}/state', cb, qos, raw=True)
e = EventsExecutor(); e.add_node(n)
while not stop:
    e.spin_once(timeout_sec=0.05)
"""


def config():
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    return NodeConfig.from_values({"wheels": vc.WHEELS, "mode": "lockstep"},
                                  {w.name: {"side": w.side or "", "tir": w.tir}
                                   for w in cfg.wheels})


class TimerModeTires(vc.RosTires):
    """The timer mode on /clock with step_on_input, by the order rules it needs."""

    def __init__(self, rate_hz: float):
        super().__init__()
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        self.Clock = Clock
        self.clock = self.node.create_publisher(
            Clock, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.tick_ns = int(round(1e9 / rate_hz))
        deadline = time.monotonic() + 20
        while not self.clock.get_subscription_count():
            assert time.monotonic() < deadline, "the node's /clock subscription"
            self.executor.spin_once(timeout_sec=0.05)
        self.primed = False

    def _clock(self, t_ns):
        c = self.Clock()
        c.clock.sec, c.clock.nanosec = divmod(t_ns, 10**9)
        self.clock.publish(c)

    def exchange(self, stamp_ns, states):
        stamp_ns += 10**9            # /clock cannot be negative: the run starts at 1 s
        if not self.primed:          # the first input produced nothing: prime one step early
            self.primed = True
            self._clock(stamp_ns - 10**6)
            time.sleep(0.05)
            for w in self.wheels:
                self.pub[w].publish(cdr.encode_odometry(stamp_ns - 10**6, "odom", w,
                                                        *states[w]))
            time.sleep(0.05)
        at_tick = stamp_ns % self.tick_ns == 0
        if not at_tick:
            self._clock(stamp_ns)
        for w in self.wheels:
            self.pub[w].publish(cdr.encode_odometry(stamp_ns, "odom", w, *states[w]))
        if at_tick:
            self._clock(stamp_ns)
        return self._wait(stamp_ns)

    def _wait(self, stamp_ns):
        keys = [(w, stamp_ns) for w in self.wheels]
        deadline = time.monotonic() + self.timeout
        while not all(k in self.got for k in keys):
            self.executor.spin_once(timeout_sec=0.01)
            if time.monotonic() > deadline:
                raise RuntimeError(f"timer mode: no wrenches for {stamp_ns}")
        return {w: self.got.pop((w, stamp_ns)) for w in self.wheels}


def start(mode: str, profile: str | None):
    py = sys.executable
    if mode == "echo":
        return subprocess.Popen([py, "-c", ECHO.format(root=ROOT, wheels=vc.WHEELS)])
    params = ["--params-file", tire_properties.shipped_file("car4.yaml"),
              "-p", "input_reliability:=reliable", "--log-level", "warn"]
    if mode == "lockstep":
        params += ["-p", "mode:=lockstep"]
    else:
        params += ["-p", "use_sim_time:=true", "-p", "step_on_input:=true",
                   "-p", "rate_hz:=1.0"]
    pre = ["-m", "cProfile", "-o", profile] if profile and mode == "lockstep" else []
    mod = ["-m", "tire_model.ros.node"]
    return subprocess.Popen([py, *pre, *mod, "--ros-args", *params])


def run(mode: str, seconds: float, profile: str | None):
    cfg = config()
    proc = None
    if mode == "inproc":
        tires = vc.InProcessTires(cfg)
    else:
        proc = start(mode, profile)
        tires = TimerModeTires(1.0) if mode == "timer" else vc.RosTires()
    try:
        vehicle = vc.make_vehicle(vc.Car(), cfg, 20.0)
        # client share: the same loop with the tyres replaced by the last answer
        t0 = time.perf_counter()
        log = vc.simulate(tires, vehicle, 0.001, seconds,
                          lambda t: vc.step_steer_and_stop(t, 1.0, t_steer=0.5, t_stop=2.5))
        wall = time.perf_counter() - t0
    finally:
        tires.close()
        if proc is not None:
            proc.send_signal(2)
            try:
                proc.wait(20)
            except subprocess.TimeoutExpired:
                proc.kill()
    rt = sorted(log["round_trip"][10:])          # the first steps include warm-up
    p50 = statistics.median(rt) * 1e3
    p99 = rt[int(0.99 * (len(rt) - 1))] * 1e3
    client = (wall - sum(log["round_trip"])) / len(log["round_trip"]) * 1e3
    print(f"{mode:>9}: {seconds / wall:5.2f}x real time; round trip p50 {p50:.3f} ms, p99 "
          f"{p99:.3f} ms; client per step {client:.3f} ms  ({len(rt) + 10} steps, 4 wheels)",
          flush=True)
    return log


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per mode")
    ap.add_argument("--modes", nargs="+", default=["lockstep", "timer", "echo", "inproc"])
    ap.add_argument("--profile-node", help="cProfile output of the lock-step node")
    args = ap.parse_args(argv)
    print(f"bench_cosim: 4 wheels, 1 ms steps, {args.seconds:g} s per mode, "
          f"{os.cpu_count()} CPUs (shared machine: compare within one run)")
    for mode in args.modes:
        run(mode, args.seconds, args.profile_node)
    if args.profile_node and os.path.exists(args.profile_node):
        import pstats
        pstats.Stats(args.profile_node).sort_stats("tottime").print_stats(15)
    return 0


if __name__ == "__main__":
    sys.exit(main())
