#!/usr/bin/env python3
"""A vehicle model co-simulated with ``tire_node`` in lock-step: copy it and make it yours.

    .venv/bin/python examples/vehicle_cosim.py --start-node --plot out/cosim.png

The car is a rigid body moving in the road plane (x, y, yaw) with four spinning wheels,
integrated with explicit (forward) Euler at ``--dt`` [s]. Every step it publishes the four
wheel states (``nav_msgs/Odometry``, stamped with its simulation time), waits for the four
``wheels/<w>/wrench`` of that stamp, and integrates on. The node runs with
``mode:=lockstep``: no ``/clock``, no timer, no ordering rules (README "Co-simulation").
``--start-node`` starts the node itself; without it, start one yourself:

    .venv/bin/tire_node --ros-args --params-file config/car4.yaml -p mode:=lockstep \\
        -p input_reliability:=reliable

The maneuver: 20 m/s straight, a step steer of ``--steer-deg`` at 0.5 s, held to 4 s, then
straight and full braking to a stop; it plots yaw rate and speed. ``--in-process`` runs the
same tyres in this process through the node's message path (no ROS graph), bit-identical.

Frames (README "Frames and signs"): world REP 103; each wheel's frame is its knuckle frame
(x along the wheel heading, y the spin axis to the left, z up), or with ``--spinning-frames``
the wheel link turned by its spin angle, as a URDF wheel link is. The wrench comes back in
the frame the state was given in, about the wheel centre.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tire_model import frames, magic_formula as mf, node_config, tire_properties  # noqa: E402
from tire_model.node_config import NodeConfig  # noqa: E402
from tire_model.ros import cdr  # noqa: E402

WHEELS = ("front_left", "front_right", "rear_left", "rear_right")
G = 9.81


@dataclass
class Car:
    """A 1500 kg passenger car; every length in m, mass in kg, inertia in kg m^2."""

    mass: float = 1500.0
    yaw_inertia: float = 2500.0
    a: float = 1.2                  # CG to front axle
    b: float = 1.5                  # CG to rear axle
    half_track: float = 0.8
    wheel_inertia: float = 1.0      # spin inertia of one wheel
    brake_torque: float = 700.0     # per wheel, full braking [N m]
    speed_gain: float = 400.0       # rear drive torque per m/s of speed error [N m s/m]

    @property
    def wheelbase(self) -> float:
        return self.a + self.b

    def offsets(self):
        """(x, y) of each wheel centre from the CG, body axes."""
        w = self.half_track
        return {"front_left": (self.a, w), "front_right": (self.a, -w),
                "rear_left": (-self.b, w), "rear_right": (-self.b, -w)}

    def static_loads(self):
        front = self.mass * G * self.b / self.wheelbase / 2
        rear = self.mass * G * self.a / self.wheelbase / 2
        return {w: front if w.startswith("front") else rear for w in WHEELS}


@dataclass
class Controls:
    steer: float = 0.0              # front wheels [rad]
    steer_rate: float = 0.0         # [rad/s]
    brake: float = 0.0              # 0..1 of full braking
    speed: float | None = None      # speed to hold with the rear drive [m/s]; None: coast


def step_steer_and_stop(t: float, steer_deg: float = 1.0, t_steer: float = 0.5,
                        t_stop: float = 4.0, speed: float = 20.0) -> Controls:
    """Straight, a step steer (over 20 ms) at ``t_steer``, back straight and braking at
    ``t_stop``."""
    ramp = 0.02
    delta = math.radians(steer_deg)
    if t < t_steer:
        return Controls(speed=speed)
    if t < t_stop:
        s = min(1.0, (t - t_steer) / ramp)
        return Controls(delta * s, delta / ramp if s < 1.0 else 0.0, speed=speed)
    return Controls(brake=1.0)


@dataclass
class Vehicle:
    """Planar rigid body + 4 wheel spins, explicit Euler. State in SI units."""

    car: Car
    heights: dict            # wheel-centre height over the road [m] (sets the static load)
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    u: float = 0.0           # body-frame velocity of the CG [m/s]
    v: float = 0.0
    r: float = 0.0           # yaw rate [rad/s]
    spin: dict = field(default_factory=dict)      # wheel spin rates [rad/s]
    angle: dict = field(default_factory=dict)     # wheel spin angles [rad]
    speed_error_integral: float = 0.0

    def wheel_states(self, ctl: Controls, spinning: bool = False):
        """{wheel: (position, quaternion xyzw, linear, angular)} for nav_msgs/Odometry:
        pose in the world, velocities expressed in the wheel frame."""
        out = {}
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        for w, (px, py) in self.car.offsets().items():
            delta = ctl.steer if w.startswith("front") else 0.0
            rate = ctl.steer_rate if w.startswith("front") else 0.0
            vx, vy = self.u - self.r * py, self.v + self.r * px     # body axes
            cd, sd = math.cos(delta), math.sin(delta)
            lin = (vx * cd + vy * sd, -vx * sd + vy * cd, 0.0)
            ang = (0.0, self.spin[w], self.r + rate)
            h = self.yaw + delta
            quat = (0.0, 0.0, math.sin(h / 2), math.cos(h / 2))
            if spinning:     # the wheel link: turned by its spin angle about y
                th = self.angle[w]
                q_spin = (0.0, math.sin(th / 2), 0.0, math.cos(th / 2))
                quat = _quat_mul(quat, q_spin)
                Ry = frames.quat_to_matrix(*q_spin)
                lin, ang = frames.rotate_t(Ry, lin), frames.rotate_t(Ry, ang)
            pos = (self.x + px * cy - py * sy, self.y + px * sy + py * cy, self.heights[w])
            out[w] = (pos, quat, lin, ang)
        return out

    def step(self, dt: float, ctl: Controls, wrenches: dict, spinning: bool = False) -> None:
        """Forward Euler over ``dt`` with the wrenches {wheel: (force, torque)} about the
        wheel centres, in the frames the states were given in."""
        car = self.car
        fx = fy = mz = 0.0
        drive = 0.0
        if ctl.speed is not None:
            err = ctl.speed - self.u
            self.speed_error_integral += err * dt
            drive = car.speed_gain * (err + 2.0 * self.speed_error_integral)
        new_spin = {}
        for w, (px, py) in car.offsets().items():
            force, torque = wrenches[w]
            if spinning:      # back to the knuckle frame
                th = self.angle[w]
                Ry = frames.quat_to_matrix(0.0, math.sin(th / 2), 0.0, math.cos(th / 2))
                force, torque = frames.rotate(Ry, force), frames.rotate(Ry, torque)
            delta = ctl.steer if w.startswith("front") else 0.0
            cd, sd = math.cos(delta), math.sin(delta)
            fbx, fby = force[0] * cd - force[1] * sd, force[0] * sd + force[1] * cd
            fx += fbx
            fy += fby
            mz += torque[2] + px * fby - py * fbx
            # wheel spin: road torque about the spin axis, drive and brake
            t_road = torque[1] + (drive / 2 if w.startswith("rear") else 0.0)
            om = self.spin[w]
            t_brake = ctl.brake * car.brake_torque
            om_new = om + dt / car.wheel_inertia * (t_road - math.copysign(t_brake, om))
            if t_brake > 0.0 and (om == 0.0 or om_new * om < 0.0) and abs(t_road) <= t_brake:
                om_new = 0.0          # the brake holds the wheel (static friction)
            new_spin[w] = om_new
            self.angle[w] = (self.angle[w] + om * dt) % (2 * math.pi)
        m = car.mass
        du = fx / m + self.r * self.v
        dv = fy / m - self.r * self.u
        dr = mz / car.yaw_inertia
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        self.x += dt * (self.u * cy - self.v * sy)
        self.y += dt * (self.u * sy + self.v * cy)
        self.yaw += dt * self.r
        self.u += dt * du
        self.v += dt * dv
        self.r += dt * dr
        self.spin = new_spin


def _quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def make_vehicle(car: Car, cfg: NodeConfig, speed: float) -> Vehicle:
    """The car at ``speed`` [m/s], wheels rolling, each wheel centre at the height that
    gives its static load by the tyre's vertical stiffness."""
    tir = node_config.load_tires(cfg)
    heights, spin = {}, {}
    for w, fz in car.static_loads().items():
        p = tir[w]
        heights[w] = p.UNLOADED_RADIUS - fz / p.VERTICAL_STIFFNESS
        c = mf.Coefficients(p)
        spin[w] = speed / mf.effective_rolling_radius(c, fz, speed / p.UNLOADED_RADIUS)
    return Vehicle(car, heights, u=speed, spin=spin, angle={w: 0.0 for w in WHEELS})


# --- the tyres: tire_node over ROS 2, or its message path in this process -----------------
class InProcessTires:
    """The node's message path (tire_model.ros.messages.MessagePath) in lock-step, here."""

    def __init__(self, cfg: NodeConfig):
        from tire_model.ros.messages import MessagePath
        self.path = MessagePath(cfg, node_config.load_tires(cfg))
        self.frames = {w.name: w.frame for w in cfg.wheels}
        self.kinds = {w: ("wrench",) for w in self.frames}     # what a client subscribes

    def exchange(self, stamp_ns: int, states: dict) -> dict:
        for w, st in states.items():
            raw = cdr.encode_odometry(stamp_ns, "odom", self.frames[w], *st)
            if self.path.on_state(w, raw, None) is None:
                raise RuntimeError(f"{w}: input rejected: {self.path.stats[w].reason}")
        self.path.advance_lockstep()
        if self.path.grid.model_ns != stamp_ns:
            raise RuntimeError(f"no outputs at {stamp_ns} ns")
        out = {}
        for w, enc in self.path.encoded_outputs(self.kinds):
            _, _, force, torque = cdr.decode_wrench_stamped(enc["wrench"])
            out[w] = (force, torque)
        return out

    def close(self):
        pass


class RosTires:
    """tire_node over ROS 2: raw publishers and subscriptions (no message objects)."""

    def __init__(self, wheels=WHEELS, timeout: float = 5.0, discovery: float = 20.0):
        import rclpy
        from geometry_msgs.msg import WrenchStamped
        from nav_msgs.msg import Odometry
        from rclpy.experimental import EventsExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        self.rclpy = rclpy
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("vehicle_cosim", context=self.context)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.wheels = tuple(wheels)
        self.pub = {w: self.node.create_publisher(Odometry, f"wheels/{w}/state", qos)
                    for w in self.wheels}
        self.got: dict = {}
        for w in self.wheels:
            self.node.create_subscription(WrenchStamped, f"wheels/{w}/wrench",
                                          lambda raw, w=w: self._on_wrench(w, raw), qos,
                                          raw=True)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.timeout = timeout
        deadline = time.monotonic() + discovery
        while not all(p.get_subscription_count() for p in self.pub.values()) or \
                not all(self.node.count_publishers(f"wheels/{w}/wrench") for w in self.wheels):
            if time.monotonic() > deadline:
                raise RuntimeError("tire_node not found on this ROS_DOMAIN_ID (is it running "
                                   "with mode:=lockstep?)")
            self.executor.spin_once(timeout_sec=0.05)
        self.discovery = discovery
        self.served = False

    def _on_wrench(self, w, raw):
        stamp, _, force, torque = cdr.decode_wrench_stamped(raw)
        self.got[(w, stamp)] = (force, torque)

    def handshake(self, stamp_ns: int, states: dict) -> None:
        """Before the first step: until the node's wrench writers have matched our readers.
        A writer drops what it publishes before it matched a reader (the first step's
        outputs, published once, would never come), and this side sees only its readers'
        half of the match. So: a probe run stamped after the first step, one step a second
        with its states, until a step is answered on every wheel (each writer delivers in
        order: nothing of the probe is left on its way); the first step, stamped before
        the probe's, then restarts the node's run (README "Co-simulation"): undeflected
        tyres, nothing buffered, the first input served."""
        deadline = time.monotonic() + self.discovery
        probe = stamp_ns
        while True:
            probe += 10**9
            for w in self.wheels:
                self.pub[w].publish(cdr.encode_odometry(probe, "odom", w, *states[w]))
            keys = [(w, probe) for w in self.wheels]
            step = time.monotonic() + 0.5
            while time.monotonic() < step and not all(k in self.got for k in keys):
                self.executor.spin_once(timeout_sec=0.01)
            if all(k in self.got for k in keys):
                break
            if time.monotonic() > deadline:
                raise RuntimeError("tire_node's wrenches do not reach this client (probe "
                                   f"steps for {self.discovery} s; see /diagnostics)")
        self.got.clear()
        self.served = True

    def exchange(self, stamp_ns: int, states: dict) -> dict:
        if not self.served:
            self.handshake(stamp_ns, states)
        for w in self.wheels:
            self.pub[w].publish(cdr.encode_odometry(stamp_ns, "odom", w, *states[w]))
        keys = [(w, stamp_ns) for w in self.wheels]
        got = self.got
        deadline = None
        while not all(k in got for k in keys):
            self.executor.spin_once(timeout_sec=0.01)
            if deadline is None:
                deadline = time.monotonic() + self.timeout
            elif time.monotonic() > deadline:
                raise RuntimeError(f"no wrenches for {stamp_ns} ns from tire_node within "
                                   f"{self.timeout} s (see /diagnostics)")
        return {w: got.pop((w, stamp_ns)) for w in self.wheels}

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def start_node(params: list[str]) -> subprocess.Popen:
    """tire_node in lock-step with the shipped four-wheel configuration."""
    cfg = tire_properties.shipped_file("car4.yaml")
    return subprocess.Popen([sys.executable, "-m", "tire_model.ros.node", "--ros-args",
                             "--params-file", cfg, "-p", "mode:=lockstep",
                             "-p", "input_reliability:=reliable", *params])


def simulate(tires, vehicle: Vehicle, dt: float, duration: float, controls=step_steer_and_stop,
             spinning: bool = False, log_every: int = 1):
    """Run the closed loop; returns a log {name: list} with t, speed (forward, body x), yaw_rate, x, y, yaw,
    steer and the round-trip times [s]."""
    dt_ns = int(round(dt * 1e9))
    log = {k: [] for k in ("t", "speed", "yaw_rate", "x", "y", "yaw", "steer", "round_trip")}
    steps = int(round(duration / dt))
    for k in range(steps + 1):
        t = k * dt_ns * 1e-9
        ctl = controls(t)
        states = vehicle.wheel_states(ctl, spinning)
        t0 = time.perf_counter()
        wrenches = tires.exchange(k * dt_ns, states)
        rt = time.perf_counter() - t0
        if k % log_every == 0:
            for key, val in (("t", t), ("speed", vehicle.u),
                             ("yaw_rate", vehicle.r), ("x", vehicle.x), ("y", vehicle.y),
                             ("yaw", vehicle.yaw), ("steer", ctl.steer), ("round_trip", rt)):
                log[key].append(val)
        if k < steps:
            vehicle.step(dt, ctl, wrenches, spinning)
    return log


def single_track_yaw_rate(cfg: NodeConfig, car: Car, speed: float, steer: float) -> float:
    """Steady yaw rate [rad/s] of the linear single-track model with the tyres' pneumatic
    trail t: the axle forces act t behind the contact points, so
    r = u delta / (L + m u^2 / L ((b + t_f) / C_f - (a - t_r) / C_r)), C the axle
    cornering stiffnesses [N/rad] at the static loads (from the Magic Formula at alpha ~ 0)."""
    tir = node_config.load_tires(cfg)
    loads = car.static_loads()
    stiff, trail = {}, {}
    for axle, w in (("f", "front_left"), ("r", "rear_left")):
        c = mf.Coefficients(tir[w])
        h = 1e-5
        p, m_ = (mf.evaluate(c, loads[w], 0.0, s * h, 0.0, speed) for s in (1.0, -1.0))
        stiff[axle] = -2 * (p.fy - m_.fy) / (2 * h)          # two tyres per axle
        trail[axle] = -(p.mz - m_.mz) / (p.fy - m_.fy)
    L, m = car.wheelbase, car.mass
    under = m / L * ((car.b + trail["f"]) / stiff["f"] - (car.a - trail["r"]) / stiff["r"])
    return speed * steer / (L + under * speed ** 2)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dt", type=float, default=0.001, help="vehicle step [s] (default 0.001)")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    ap.add_argument("--steer-deg", type=float, default=1.0)
    ap.add_argument("--start-node", action="store_true", help="start tire_node (lock-step)")
    ap.add_argument("--in-process", action="store_true", help="no ROS: the message path here")
    ap.add_argument("--spinning-frames", action="store_true",
                    help="wheel frames turned by the spin angle (URDF wheel links)")
    ap.add_argument("--plot", help="write yaw rate and speed against time to this PNG")
    args = ap.parse_args(argv)
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    cfg = NodeConfig.from_values({**{k: getattr(cfg, k) for k in ("substep_s",)},
                                  "mode": "lockstep", "wheels": WHEELS},
                                 {w.name: {"side": w.side or "", "tir": w.tir}
                                  for w in cfg.wheels})
    car = Car()
    node = None
    if args.in_process:
        tires = InProcessTires(cfg)
    else:
        if args.start_node:
            node = start_node([])
        tires = RosTires()
    try:
        vehicle = make_vehicle(car, cfg, 20.0)
        started = time.perf_counter()
        log = simulate(tires, vehicle, args.dt, args.duration,
                       lambda t: step_steer_and_stop(t, args.steer_deg),
                       spinning=args.spinning_frames)
        wall = time.perf_counter() - started
    finally:
        tires.close()
        if node is not None:
            node.terminate()
            node.wait(10)
    r_pred = single_track_yaw_rate(cfg, car, 20.0, math.radians(args.steer_deg))
    i = min(range(len(log["t"])), key=lambda j: abs(log["t"][j] - 3.5))
    print(f"{args.duration:g} s simulated in {wall:.2f} s ({args.duration / wall:.2f}x real "
          f"time); yaw rate at 3.5 s {log['yaw_rate'][i]:.5f} rad/s, single-track "
          f"{r_pred:.5f} rad/s; final speed {log['speed'][-1]:.3f} m/s")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        ax1.plot(log["t"], log["yaw_rate"], label="co-simulation")
        ax1.axhline(r_pred, ls="--", c="k", lw=0.8, label="single-track with trail")
        ax1.set_ylabel("yaw rate [rad/s]")
        ax1.legend()
        ax2.plot(log["t"], log["speed"])
        ax2.set_ylabel("speed [m/s]")
        ax2.set_xlabel("time [s]")
        os.makedirs(os.path.dirname(os.path.abspath(args.plot)), exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
