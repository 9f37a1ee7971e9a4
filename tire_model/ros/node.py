"""``tire_node``: serve Magic Formula tyre wrenches for N wheels on a fixed-rate timer.

A thin rclpy adapter: parameters, subscriptions, the timer, publishing and diagnostics.
Everything between the bytes it receives and the bytes it publishes is
:class:`tire_model.ros.messages.MessagePath`, the same path ``tire-bag replay`` runs.
Topics, frames, parameters and QoS: README "ROS 2 node".
"""
from __future__ import annotations

import gc
import signal
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import (FloatingPointRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
from rclpy.clock import Clock, ClockChange, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.type_support import check_is_valid_msg_type
from std_msgs.msg import Float64MultiArray

from .. import jit, node_config
from ..node_config import GLOBAL, PER_WHEEL, RUNTIME, ConfigError, NodeConfig, WheelConfig
from ..tir_reader import TirError
from ..tire_grid import TireGrid
from .messages import MessagePath

_KIND = {float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
         tuple: ParameterType.PARAMETER_STRING_ARRAY, bool: ParameterType.PARAMETER_BOOL}


class TireNode(Node):
    """See the module docstring and the README."""

    def __init__(self, **kwargs):
        super().__init__("tire_node", **kwargs)
        self.cfg = self._declare()
        self.tir = node_config.load_tires(self.cfg, warn=self.get_logger().warning)
        self.path = MessagePath(self.cfg, self.tir, on_reject=self._log_reject)
        # compile (first run) or load the compiled tyre step before anything is subscribed
        # or timed: compilation must cost no input and no model time
        took = self.path.grid.warm_up_s + self.path.warm_up()
        self.get_logger().info(f"tyre model compiled or loaded from the cache in {took:.2f} s"
                               f" (cache: {jit.CACHE_DIR})")
        self.late_ticks = 0
        self.ticks = 0
        self._last_tick_ns: int | None = None

        reliability = (ReliabilityPolicy.RELIABLE if self.cfg.input_reliability == "reliable"
                       else ReliabilityPolicy.BEST_EFFORT)
        # deep enough for everything the grid can buffer between two ticks (polled inputs)
        in_qos = QoSProfile(depth=TireGrid.MAX_SAMPLES, reliability=reliability,
                            history=HistoryPolicy.KEEP_LAST)
        # a reliable writer drops what a slow reader has not acknowledged beyond its depth:
        # 1000 outputs (1 s at 1 kHz) let a recorder that was not scheduled for a while catch
        # up (with depth 10 a 60 s recording lost 2310 outputs, tire-bag record counted them)
        out_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.pub = {}
        # With the timer alone stepping the model, inputs are taken at each tick, all that
        # arrived since the last (the same ones a callback would have buffered by then):
        # no executor callback per message, which cost more than the model (README
        # "Performance"). step_on_input and lock-step step on arrival: callbacks.
        self.polled = self.cfg.mode == "timer" and not self.cfg.step_on_input
        self._polled_loads: list = []
        self._polled_states: list = []
        for w in self.cfg.wheel_names:
            # raw: the message path decodes the few numbers it needs straight from CDR
            if self.cfg.load_source == "topic":
                self._input(WrenchStamped, f"wheels/{w}/load", in_qos,
                            lambda m, w=w: self.path.on_load(w, m), self._polled_loads, w)
            self._input(Odometry, f"wheels/{w}/state", in_qos,
                        lambda m, w=w: self._on_state(w, m), self._polled_states, w)
            self.pub[w] = {
                kind: self._output_publisher(w, kind, cls, out_qos)
                for kind, cls in (("wrench", WrenchStamped), ("contact_wrench", WrenchStamped),
                                  ("slip", Float64MultiArray))}
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", out_qos)
        self._kinds, self._kinds_at = {}, -1.0
        self.lockstep = self.cfg.mode == "lockstep"
        self._jumps = 0
        if self.lockstep:
            # co-simulation: inputs drive the model, no timer steps; diagnostics on a steady
            # clock, so that a missing input is reported even when /clock stands still
            self.timer = None
            self.diag_timer = self.create_timer(1.0, self._publish_diagnostics,
                                                clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self.timer = self.create_timer(1.0 / self.cfg.rate_hz, self._on_timer)
            self.diag_timer = self.create_timer(1.0, self._publish_diagnostics)
        # On /clock (use_sim_time) the clock's own moves tick the node, not the timer: rclpy's
        # EventsExecutor can run a sim-time timer twice for one expiry, and each run moves its
        # next expiry a period on, so the tick after it was skipped and its outputs came only
        # when the clock moved again (a simulator waiting for them stood still). A clock jump
        # callback runs every time the time is set, whatever the executor does.
        self._sim_next: int | None = None      # the next tick time on /clock [ns]
        # on /clock now: read at every tick of the timer, kept by _on_clock_jump (rclpy calls
        # it when ROS time is switched on or off); the clock's own property cost 2-2.5 us a
        # tick (2-4 % of a four-wheel tick at 1 kHz, bench/bench_tick.py)
        self._on_sim = self.get_clock().ros_time_is_active
        self._jump = (None if self.lockstep else self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=Duration(nanoseconds=1),
                          min_backward=Duration(nanoseconds=-1), on_clock_change=True),
            post_callback=self._on_clock_jump))
        self._pending: NodeConfig | None = None
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        timing = ("in lock-step with their inputs" if self.lockstep
                  else f"at {self.cfg.rate_hz:g} Hz")
        self.get_logger().info(
            f"serving {len(self.cfg.wheels)} wheels {timing}, substep "
            f"{self.path.grid.substep_s * 1e3:g} ms, model {self.cfg.model}, load from "
            f"{self.cfg.load_source}")

    def _input(self, msg_type, topic: str, qos, callback, polled: list, wheel: str) -> None:
        """A raw input subscription: with a callback, or (``self.polled``) an rcl
        subscription of this node that no executor waits on, taken from in :meth:`_tick`."""
        if not self.polled:
            self.create_subscription(msg_type, topic, callback, qos, raw=True)
            return
        check_is_valid_msg_type(msg_type)
        with self.handle:
            handle = _rclpy.Subscription(self.handle, msg_type, topic, qos.get_c_qos_profile())
        polled.append((wheel, handle, msg_type))

    def _take_inputs(self, now: int) -> None:
        """Every input that arrived since the last tick, in arrival order per topic; the
        loads first, so that a state meets the newest load."""
        path = self.path
        for w, handle, msg_type in self._polled_loads:
            while (taken := handle.take_message(msg_type, True)) is not None:
                path.on_load(w, taken[0])
        for w, handle, msg_type in self._polled_states:
            raws = []
            while (taken := handle.take_message(msg_type, True)) is not None:
                raws.append(taken[0])
            if len(raws) == 1:
                path.on_state(w, raws[0], now)
            elif raws:
                path.on_states(w, raws, now)

    def destroy_node(self) -> None:
        if self._jump is not None:
            self._jump.unregister()
            self._jump = None
        for _, handle, _ in self._polled_loads + self._polled_states:
            handle.destroy_when_not_in_use()
        self._polled_loads, self._polled_states = [], []
        super().destroy_node()

    def _output_publisher(self, w: str, kind: str, cls, qos):
        """An output publisher. In lock-step its topic is encoded and published only while
        it has subscribers (publishing reliable to another process costs 10-80 us a message here,
        and a co-simulation client mostly reads only the wrench): the subscriber counts
        are read again every ``_KINDS_REFRESH_S``, so a new subscriber's first outputs come
        within that of its discovery."""
        return self.create_publisher(cls, f"wheels/{w}/{kind}", qos)

    _KINDS_REFRESH_S = 0.02

    def _wanted_kinds(self) -> dict:
        now = time.monotonic()
        if now - self._kinds_at > self._KINDS_REFRESH_S:
            self._kinds_at = now
            self._kinds = {w: tuple(k for k, pub in pubs.items()
                                    if pub.get_subscription_count())
                           for w, pubs in self.pub.items()}
        return self._kinds

    # --- parameters ----------------------------------------------------------------------
    def _declare_one(self, name: str, spec, default) -> object:
        text = spec.description + (f" (one of: {', '.join(repr(c) for c in spec.choices)})"
                                   if spec.choices else "")
        descr = ParameterDescriptor(description=text, type=_KIND[type(spec.default)],
                                    read_only=not spec.runtime)
        if spec.range is not None:
            descr.floating_point_range = [FloatingPointRange(from_value=spec.range[0],
                                                             to_value=spec.range[1])]
        try:
            value = self.declare_parameter(
                name, list(default) if isinstance(default, tuple) else default, descr).value
        except Exception as exc:   # rclpy raises several types; all mean a bad value
            raise ConfigError(f"parameter '{name}': {exc}") from None
        return tuple(value) if isinstance(spec.default, tuple) else value

    def _declare(self) -> NodeConfig:
        """Declare every parameter from its spec; the validated configuration."""
        values = {name: self._declare_one(name, spec, spec.default)
                  for name, spec in GLOBAL.items()}
        wheel_values = {}
        for w in values["wheels"]:
            if not w:
                raise ConfigError("parameter 'wheels' must be distinct non-empty names")
            wheel_values[w] = {key: self._declare_one(f"{w}.{key}", PER_WHEEL[key], default)
                               for key, default in WheelConfig.defaults(w).items()}
        return NodeConfig.from_values(values, wheel_values)

    def _changes(self, params) -> dict:
        return {p.name: p.value for p in params if p.name in RUNTIME}

    def _validate_parameters(self, params) -> SetParametersResult:
        """rclpy's on-set callback: validate only (the same checks as at start-up and in
        tire-bag replay); the post-set callback applies."""
        try:
            new = self.cfg.replace(**self._changes(params))
            node_config.make_tires(new, self.tir)        # would the tyres build?
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params) -> None:
        changes = self._changes(params)
        if not changes:
            return
        old, self.cfg = self.cfg, self.cfg.replace(**changes)
        self.path.reconfigure(self.cfg)
        if self.cfg.rate_hz != old.rate_hz and self.timer is not None:
            self.timer.cancel()
            self.timer = self.create_timer(1.0 / self.cfg.rate_hz, self._on_timer)
            self._sim_next = None
        self.get_logger().info(f"parameters changed: {changes}")

    # --- inputs --------------------------------------------------------------------------
    def _log_reject(self, w: str, kind: str, reason: str) -> None:
        n = self.path.stats[w].rejected_total
        if n == 1 or n % 1000 == 0:
            self.get_logger().warning(f"wheel {w}: input rejected ({n} so far): {reason}")

    def _on_state(self, w: str, raw: bytes) -> None:
        if self.lockstep:
            if self.path.on_state(w, raw, None) is not None:
                n = self.path.advance_lockstep()
                grid = self.path.grid
                if grid.clock_jumps + grid.restarts != self._jumps:
                    self._jumps = grid.clock_jumps + grid.restarts
                    self.get_logger().warning("lock-step: inputs jumped in time (a restart of "
                                              "the simulation): tyre states reset")
                if n > 0:
                    self._publish_outputs()
            return
        now = self.get_clock().now().nanoseconds
        if self.path.on_state(w, raw, now) is not None and self.cfg.step_on_input:
            ready = self.path.grid.ready_ns(now)
            if ready is not None:
                self._catch_up(ready)
                self._advance(ready)

    # --- timer ---------------------------------------------------------------------------
    def _on_timer(self) -> None:
        if not self._on_sim:            # on /clock: _on_clock_jump ticks
            self._tick()

    def _on_clock_jump(self, jump) -> None:
        """The ROS clock was set (a /clock message): tick when it reached the next time of
        the rate grid (k / rate_hz), or went back (``_tick`` sees the jump and resets)."""
        self._on_sim = self.get_clock().ros_time_is_active
        if not self._on_sim or jump.clock_change == ClockChange.ROS_TIME_ACTIVATED:
            # switched to /clock at run time: its first message ticks (the clock is at 0, or
            # a stale time, until then: a tick now was a second clock jump)
            self._sim_next = None
            return
        now = self.get_clock().now().nanoseconds
        p = int(round(1e9 / self.cfg.rate_hz))
        nxt = self._sim_next
        if nxt is None or now >= nxt or now < nxt - p:
            self._sim_next = now - now % p + p
            self._tick()

    def _tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self.polled:
            self._take_inputs(now)
        self.ticks += 1
        period = 1e9 / self.cfg.rate_hz
        last = self._last_tick_ns
        if last is not None and now - last > 1.5 * period:
            self.late_ticks += 1
        self._last_tick_ns = now
        self._catch_up(now)
        self._advance(now)

    def _catch_up(self, now: int) -> None:
        """Publish an output for every period of model time that passed without one, each
        at its own model stamp, before the tick's own: a subscriber sees the full output
        rate however late the timer came, and a recording holds what offline replay writes
        (on /clock the stamps are the rate grid's). Ticks come late when the machine is
        busy (rclpy then skips the periods it missed), or on /clock, where rclpy keeps
        only the newest clock message (depth 1) and several steps arrive as one."""
        grid = self.path.grid
        m = grid.model_ns
        p = int(round(1e9 / self.cfg.rate_hz))      # the output period [ns]
        if m is None or not 0 <= now - m <= grid.max_catchup_ns:
            return          # nothing served yet, or a clock jump: _advance resets
        # up to half a period before the tick's own output: no two outputs closer than that
        for t in range(m + p, now - now % grid.substep_ns - p // 2, p):
            self._advance(t)

    def _advance(self, t_ns: int | None) -> None:
        """Run the model up to t_ns and publish what it produced."""
        if t_ns is None:
            return
        n = self.path.advance_to(t_ns)
        if n < 0:
            self.get_logger().warning("clock jumped (backwards, or forwards by more than "
                                      "max_catchup_s): tyre states reset")
            return
        if n == 0:
            return
        self._publish_outputs()

    def _publish_outputs(self) -> None:
        # lock-step only: the timer mode publishes every topic (a recorder joining it
        # lost its first seconds with the counts read from another thread's discovery)
        kinds = self._wanted_kinds() if self.lockstep else None
        pub = self.pub
        for w, kind, raw in self.path.outputs(kinds):   # raw: no message objects built
            pub[w][kind].publish(raw)

    # --- diagnostics ---------------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        now = self.get_clock().now()
        arr = DiagnosticArray()
        arr.header.stamp = now.to_msg()
        for w in self.cfg.wheel_names:
            level, message, values = self.path.status(w, now.nanoseconds, self.late_ticks)
            values["ticks"] = self.ticks
            arr.status.append(DiagnosticStatus(
                level=bytes([level]), name=f"tire_model: {w}", hardware_id=w, message=message,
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
    if node.cfg.executor == "events":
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
