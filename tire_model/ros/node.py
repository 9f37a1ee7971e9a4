"""``tire_node``: serve Magic Formula tyre wrenches for N wheels on a fixed-rate timer.

A thin rclpy adapter around :class:`tire_model.tire_grid.TireGrid`: it converts messages,
owns the timer and publishes. Topics, frames, parameters and QoS: README "ROS 2 node".
"""
from __future__ import annotations

import gc
import math
import signal
import sys

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import (FloatingPointRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray

from .. import node_config
from . import cdr
from ..node_config import ConfigError
from ..tire_grid import SLIP_FIELDS, sample_from_wheel_state, slip_values, wheel_frame_wrench
from ..tir_reader import TirError
from ..transient import TIRE_FLAGS

SLIP_LABEL = ",".join(SLIP_FIELDS)
RUNTIME = {name for name, (*_, runtime) in node_config.GLOBAL.items() if runtime}


def _flag_names(bits: int) -> str:
    return ",".join(k for k, v in TIRE_FLAGS.items() if bits & v) or "none"


class TireNode(Node):
    """See the module docstring and the README."""

    def __init__(self, **kwargs):
        super().__init__("tire_node", **kwargs)
        self._declare()
        self.wheel_names = list(self.get_parameter("wheels").value)
        if not self.wheel_names or len(set(self.wheel_names)) != len(self.wheel_names):
            raise ConfigError(f"parameter 'wheels' must be distinct non-empty names, is "
                              f"{self.wheel_names}")
        self.wheel_cfg = {}
        for w in self.wheel_names:
            self.wheel_cfg[w] = self._declare_wheel(w)
        # parameter values cached: get_parameter is too slow for per-message use
        self._params = {name: self.get_parameter(name).value for name in self._declared}
        self.service = self._build_grid()
        self.stats = {w: {"received": 0, "rejected": 0, "reason": "", "limited": 0}
                      for w in self.wheel_names}
        self.late_ticks = 0
        self.ticks = 0
        self.clock_jumps = 0
        self._last_tick_ns: int | None = None
        self._load = {w: None for w in self.wheel_names}
        self._step_on_input = self._p("step_on_input")

        reliability = (ReliabilityPolicy.RELIABLE if self._p("input_reliability") == "reliable"
                       else ReliabilityPolicy.BEST_EFFORT)
        in_qos = QoSProfile(depth=50, reliability=reliability, history=HistoryPolicy.KEEP_LAST)
        out_qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.pub = {}
        for w in self.wheel_names:
            # raw: the node reads 14 numbers of the Odometry, decoded straight from CDR
            self.create_subscription(Odometry, f"wheels/{w}/state",
                                     lambda m, w=w: self._on_state(w, m), in_qos, raw=True)
            if self._p("load_source") == "topic":
                self.create_subscription(WrenchStamped, f"wheels/{w}/load",
                                         lambda m, w=w: self._on_load(w, m), in_qos)
            self.pub[w] = (self.create_publisher(WrenchStamped, f"wheels/{w}/wrench", out_qos),
                           self.create_publisher(WrenchStamped, f"wheels/{w}/contact_wrench",
                                                 out_qos),
                           self.create_publisher(Float64MultiArray, f"wheels/{w}/slip",
                                                 out_qos))
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", out_qos)
        self.timer = self.create_timer(1.0 / self._p("rate_hz"), self._tick)
        self.diag_timer = self.create_timer(1.0, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(
            f"serving {len(self.wheel_names)} wheels at {self._p('rate_hz'):g} Hz, substep "
            f"{self.service.substep_s * 1e3:g} ms, model {self._p('model')}, load from "
            f"{self._p('load_source')}")

    # --- parameters ----------------------------------------------------------------------
    def _declare(self):
        self._declared = []
        for name, (default, desc, rule, runtime) in node_config.GLOBAL.items():
            kind = {float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
                    list: ParameterType.PARAMETER_STRING_ARRAY,
                    bool: ParameterType.PARAMETER_BOOL}[type(default)]
            choices = rule if isinstance(default, str) else None
            text = desc + (f" (one of: {', '.join(choices)})" if choices else "")
            descr = ParameterDescriptor(description=text, type=kind, read_only=not runtime)
            if isinstance(default, float):
                descr.floating_point_range = [FloatingPointRange(from_value=rule[0],
                                                                 to_value=rule[1])]
            try:
                self.declare_parameter(name, default, descr)
            except Exception as exc:   # rclpy raises several types; all mean a bad value
                raise ConfigError(f"parameter '{name}': {exc}") from None
            if choices:
                node_config.check(name, self.get_parameter(name).value)
            self._declared.append(name)

    def _declare_wheel(self, w: str) -> dict:
        values = {}
        for key, default in node_config.wheel_defaults(w).items():
            name = f"{w}.{key}"
            kind = (ParameterType.PARAMETER_DOUBLE if isinstance(default, float)
                    else ParameterType.PARAMETER_STRING)
            try:
                self.declare_parameter(name, default, ParameterDescriptor(
                    description=node_config.PER_WHEEL[key][1], type=kind, read_only=True))
            except Exception as exc:   # rclpy raises several types; all mean a bad value
                raise ConfigError(f"parameter '{name}': {exc}") from None
            values[key] = self.get_parameter(name).value
        return node_config.wheel_config(w, values)

    def _p(self, name):
        return self._params[name]

    def _cfg(self) -> dict:
        return {**self._params, "wheel_cfg": self.wheel_cfg}

    def _build_grid(self):
        self.tir = node_config.load_tires(self._cfg(), warn=self.get_logger().warning)
        return node_config.build_grid(self._cfg(), self.tir)

    def _on_set_parameters(self, params) -> SetParametersResult:
        new = {}
        for p in params:
            if p.name not in RUNTIME:
                continue
            try:               # the same validation as at start-up and in tire-bag replay
                node_config.check(p.name, p.value)
            except ConfigError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            new[p.name] = p.value
        if not new:
            return SetParametersResult(successful=True)
        old = dict(self._params)
        self._params.update(new)
        try:
            if {"model", "friction_scale"} & set(new):
                tires = {w: node_config.make_tire(self._cfg(), w, self.tir[w])
                         for w in self.wheel_names}
                for w, t in tires.items():     # new tyres, undeflected; inputs are kept
                    self.service.wheels[w].tire = t
                self.service.reset()
            if "input_timeout_s" in new:
                self.service.timeout_ns = int(new["input_timeout_s"] * 1e9)
            if "rate_hz" in new:
                self.timer.cancel()
                self.timer = self.create_timer(1.0 / new["rate_hz"], self._tick)
        except ConfigError as exc:
            self._params = old
            return SetParametersResult(successful=False, reason=str(exc))
        self.get_logger().info(f"parameters changed: {new}")
        return SetParametersResult(successful=True)

    # --- inputs --------------------------------------------------------------------------
    def _reject(self, w: str, reason: str) -> None:
        st = self.stats[w]
        st["rejected"] += 1
        st["reason"] = reason
        if st["rejected"] == 1 or st["rejected"] % 1000 == 0:
            self.get_logger().warning(f"wheel {w}: input rejected ({st['rejected']} so far): "
                                      f"{reason}")

    def _on_load(self, w: str, msg: WrenchStamped) -> None:
        fz = msg.wrench.force.z
        if not (math.isfinite(fz) and fz >= 0.0):
            self._reject(w, f"prescribed load {fz!r} is not a finite non-negative force")
            return
        self._load[w] = fz

    def _on_state(self, w: str, raw: bytes) -> None:
        self.stats[w]["received"] += 1
        cfg = self.wheel_cfg[w]
        try:
            stamp, frame_id, child, pos, quat, lin, ang = cdr.decode_odometry(raw)
        except cdr.CdrError as exc:
            return self._reject(w, f"undecodable wheel state: {exc}")
        if frame_id != self._p("world_frame"):
            return self._reject(w, f"header.frame_id {frame_id!r} is not the world "
                                   f"frame {self._p('world_frame')!r}")
        if child != cfg["frame"]:
            return self._reject(w, f"child_frame_id {child!r} is not {cfg['frame']!r}")
        fz = None
        if self._p("load_source") == "topic":
            if self._load[w] is None:
                return self._reject(w, f"no prescribed load received yet on wheels/{w}/load")
            fz = self._load[w]
        try:
            sample = sample_from_wheel_state(stamp, pos, quat, lin, ang,
                                             self.tir[w].UNLOADED_RADIUS,
                                             self._p("road_height"), fz)
        except ValueError as exc:
            return self._reject(w, str(exc))
        self.service.add_sample(w, sample)
        if self._step_on_input:
            self._advance(self.service.ready_ns(self.get_clock().now().nanoseconds))

    # --- timer ---------------------------------------------------------------------------
    def _tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        self.ticks += 1
        period = 1e9 / self._p("rate_hz")
        if self._last_tick_ns is not None and now - self._last_tick_ns > 1.5 * period:
            self.late_ticks += 1
        self._last_tick_ns = now
        self._advance(now)

    def _advance(self, t_ns: int | None) -> None:
        """Run the model up to t_ns and publish what it produced."""
        if t_ns is None:
            return
        n = self.service.advance_to(t_ns)
        if n < 0:
            self.clock_jumps += 1
            self.get_logger().warning("clock jumped (backwards, or forwards by more than "
                                      "max_catchup_s): tyre states reset")
            return
        if n == 0:
            return
        stamp = self.service.model_ns
        for w, ch in self.service.wheels.items():
            if ch.output is not None and ch.steps:
                self._publish(w, ch, stamp)

    def _publish(self, w: str, ch, stamp_ns: int) -> None:
        """The three outputs of a wheel, serialized by tire_model.ros.cdr (as tire-bag replay
        writes them) and published raw: building message objects costs more than sending."""
        o = ch.output
        if o.flags & 31:
            self.stats[w]["limited"] += 1
        wrench_pub, contact_pub, slip_pub = self.pub[w]
        contact_pub.publish(cdr.encode_wrench_stamped(stamp_ns, f"{w}_contact", o.force,
                                                      o.moment))           # ISO-W, about C
        fw, mw = wheel_frame_wrench(o, ch.sample)    # about the wheel centre, wheel frame
        wrench_pub.publish(cdr.encode_wrench_stamped(stamp_ns, self.wheel_cfg[w]["frame"],
                                                     fw, mw))
        slip_pub.publish(cdr.encode_float64_multiarray(SLIP_LABEL, slip_values(o, stamp_ns)))

    # --- diagnostics ---------------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        now = self.get_clock().now().nanoseconds
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for w, ch in self.service.wheels.items():
            st = self.stats[w]
            o = ch.output
            level, msgs = DiagnosticStatus.OK, []
            if not ch.samples and ch.output is None:
                level, msgs = DiagnosticStatus.ERROR, ["no input received"]
            elif self.service.is_stale(w, now):
                level, msgs = DiagnosticStatus.WARN, ["stale input"]
            if st["rejected"]:
                level = max(level, DiagnosticStatus.WARN)
                msgs.append(f"{st['rejected']} inputs rejected (last: {st['reason']})")
            if o is not None and o.flags & TIRE_FLAGS["airborne"]:
                level = max(level, DiagnosticStatus.WARN)
                msgs.append("airborne")
            if o is not None and o.flags & 31:
                level = max(level, DiagnosticStatus.WARN)
                msgs.append(f"input outside the .tir validity ranges ({_flag_names(o.flags & 31)})")
            if self.late_ticks:
                msgs.append(f"{self.late_ticks} late ticks")
            if ch.late:
                level = max(level, DiagnosticStatus.WARN)
                msgs.append(f"{ch.late} inputs arrived after their time had been stepped")
            values = {"received": st["received"], "rejected": st["rejected"],
                      "limited_outputs": st["limited"], "late_ticks": self.late_ticks,
                      "clock_jumps": self.clock_jumps, "model_steps": ch.steps,
                      "ticks": self.ticks, "model_time": self.service.model_ns,
                      "late_inputs": ch.late,
                      "tir": self.tir[w].path}
            if o is not None:
                values.update(fz=f"{o.fz:.1f}", kappa=f"{o.kappa:.4f}", alpha=f"{o.alpha:.4f}",
                              fx=f"{o.fx:.1f}", fy=f"{o.fy:.1f}", mz=f"{o.mz:.2f}",
                              flags=_flag_names(o.flags))
            arr.status.append(DiagnosticStatus(
                level=level, name=f"tire_model: {w}", hardware_id=w,
                message="; ".join(msgs) or "OK",
                values=[KeyValue(key=k, value=str(v)) for k, v in values.items()]))
        self.diag_pub.publish(arr)


def main(argv: list[str] | None = None) -> int:
    # Signals are ours, not rclpy's: a handler that shuts the context down mid-callback
    # makes the callback fail; this one only asks the spin loop to stop between callbacks.
    stop = []
    rclpy.init(args=argv if argv is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    try:
        node = TireNode()
    except (TirError, ConfigError) as exc:
        print(f"tire_node: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 1
    if node.get_parameter("executor").value == "events":
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
    else:
        executor = SingleThreadedExecutor()
    executor.add_node(node)
    # Everything built at start-up lives as long as the node: keep the collector off it,
    # and let it run less often (its pauses showed up as latency outliers).
    gc.collect()
    gc.freeze()
    gc.set_threshold(50_000, 20, 100)
    try:
        # EventsExecutor.spin() ignores signals: spin in slices and check the flag
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if stop:
            node.get_logger().info(f"{signal.Signals(stop[0]).name}: shutting down")
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
