"""The one path between wire messages and the tire grid, for ``tire_node`` and ``tire-bag replay``.

Both adapters hand this class the serialized bytes they receive or read, and publish or
write the bytes it encodes; neither checks, converts or encodes anything itself. That is
what makes a node and a replay of the same inputs equal to the bit. No rclpy here: the
codecs are :mod:`tire_model.ros.cdr`.

Inputs (README "ROS 2 node"):

- ``wheels/<w>/state`` (``nav_msgs/Odometry``): rejected when undecodable, in another
  ``header.frame_id`` than ``world_frame`` or ``child_frame_id`` than the wheel's frame,
  stamped more than ``max_input_lead_s`` ahead of the clock (once the model clock runs; in
  lock-step ahead of the model time), with ``load_source: topic`` before
  any load arrived, or outside the input limits (:class:`~tire_model.tire_grid.InputLimits`);
- ``wheels/<w>/load`` (``geometry_msgs/WrenchStamped``, ``force.z``): rejected when
  undecodable, not finite, negative, or above ``load_fnomin`` x FNOMIN. A state is paired
  with the newest load received that is stamped at or before it; a load arriving later
  re-pairs the states not yet stepped (``LOAD_BUFFER``, :meth:`MessagePath.set_load`).

Every rejection is counted per wheel and kind, and the last reason kept, for
``/diagnostics``.
"""
from __future__ import annotations

import bisect
import math
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .. import node_config
from ..node_config import OUTPUT_KINDS, NodeConfig
from ..tire_grid import (LIMITS, N_SAMPLE, N_VALUES, SLIP_FIELDS, WheelSample, limits_row,
                         output_values, rejection, wheel_sample_row)
from ..tire_properties import TireParameters
from ..transient import I_FZ, O_FLAGS, TIRE_FLAGS
from . import cdr

SLIP_LABEL = ",".join(SLIP_FIELDS)
OUTPUT_TOPICS = OUTPUT_KINDS
LIMITED = 31            # MFResult flag bits of inputs limited to the .tir ranges
OK, WARN, ERROR = 0, 1, 2       # diagnostic_msgs/DiagnosticStatus levels

# Prescribed loads kept per wheel, by stamp: a state is paired with the newest one stamped at
# or before it, so a load published ahead of its states, or arriving after them (two topics
# are not ordered by DDS), still meets the right states, as in a replay sorted by stamp.
LOAD_BUFFER = 256


@dataclass
class InputStats:
    """Counts of one wheel's inputs."""

    received: int = 0
    rejected: Counter = field(default_factory=Counter)     # kind -> count
    reason: str = ""                                       # the last rejection's message
    limited: int = 0                                       # outputs with inputs limited

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


def _short(name: str, n: int = 64) -> str:
    """A received name for a message: a hostile 10 MB frame_id is not kept or republished."""
    return repr(name) if len(name) <= n else repr(name[:n]) + f"... ({len(name)} characters)"


def _flag_names(bits: int) -> str:
    return ",".join(k for k, v in TIRE_FLAGS.items() if bits & v) or "none"


class MessagePath:
    """Serialized inputs into a :class:`TireGrid`, its outputs into serialized messages.

    ``on_reject(wheel, kind, message)`` is called for every rejected input (the node logs
    the first and every thousandth).
    """

    def __init__(self, cfg: NodeConfig, tir: dict[str, TireParameters], on_reject=None,
                 wall_ns=time.monotonic_ns):
        self.cfg = cfg
        self.lockstep = cfg.mode == "lockstep"
        # lock-step input timeouts run on a steady clock: the model time follows the stamps
        self._wall_ns = wall_ns
        self._last_input_wall: dict[str, int | None] = {w: None for w in cfg.wheel_names}
        self._waiting_since: int | None = None   # wall time of the last step (or first input)
        self.tir = tir
        self.grid = node_config.build_grid(cfg, tir)
        self.stats = {w: InputStats() for w in cfg.wheel_names}
        self.on_reject = on_reject
        # prescribed loads by stamp (ascending) and their values [ns, N]
        self._load_stamps: dict[str, list[int]] = {w: [] for w in cfg.wheel_names}
        self._load_values: dict[str, list[float]] = {w: [] for w in cfg.wheel_names}
        self._frame = {w.name: w.frame for w in cfg.wheels}
        self._contact = {w: f"{w}_contact" for w in cfg.wheel_names}
        self._max_lead_ns = int(round(cfg.max_input_lead_s * 1e9))
        # the hot path: fixed wire layouts, compiled checks and kinematics, reused buffers
        self._layout = {w.name: cdr.OdometryLayout(cfg.world_frame, w.frame)
                        for w in cfg.wheels}
        self._limits = limits_row(LIMITS)
        self._radius = {w: float(tir[w].UNLOADED_RADIUS) for w in cfg.wheel_names}
        self._index = {w: i for i, w in enumerate(cfg.wheel_names)}
        self._encoder = cdr.OutputEncoder([(self._frame[w], self._contact[w])
                                           for w in cfg.wheel_names], SLIP_LABEL,
                                          len(SLIP_FIELDS))
        n = len(cfg.wheels)
        self._rows = np.empty((n, N_SAMPLE))
        self._values = np.empty((n, N_VALUES))
        self._set_outputs(cfg)

    def _set_outputs(self, cfg: NodeConfig) -> None:
        """Which kinds are published, and their windows of model time [ns] (0: every step);
        the window each (wheel, kind) last published in."""
        rates = cfg.output_rates
        self._out_kinds = [(k, OUTPUT_KINDS.index(k),
                            int(round(1e9 / rates[k])) if rates[k] else 0)
                           for k in OUTPUT_KINDS if k in rates]
        self._last_window = {}

    def warm_up(self) -> float:
        """Compile, or load from the cache, the compiled code of the input and output paths
        (the wheel-state check and kinematics, the output values, the encoder) by running
        them once on a throwaway wheel state; touches no state. Returns the seconds taken.
        The tyre step itself is warmed up by TireGrid. Without this, the node's first tick
        loaded them and was late."""
        t0 = time.perf_counter()
        w = self.cfg.wheels[0]
        raw = cdr.encode_odometry(0, self.cfg.world_frame, w.frame, (0.0, 0.0, 0.3),
                                  (0.0, 0.0, 0.0, 1.0), (10.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        fixed = self._layout[w.name].read(raw)   # the node's array kind (read-only view)
        row = np.empty(N_SAMPLE)
        wheel_sample_row(fixed[1], cdr.OdometryLayout.I_TWIST, self._radius[w.name],
                         self.cfg.road_height, math.nan, self._limits, row)
        wheels = np.zeros(1, dtype=np.int64)
        values = np.zeros_like(self._values)
        output_values(self.grid.out_rows.copy(), self._rows.copy(), wheels, 0.0, values)
        self._encoder.encode(values, wheels, 0)     # rewritten by the first step's outputs
        return time.perf_counter() - t0

    # --- configuration -------------------------------------------------------------------
    def reconfigure(self, cfg: NodeConfig) -> None:
        """Apply changed run-time parameters (validated already: NodeConfig.replace)."""
        old, self.cfg = self.cfg, cfg
        if (old.model, old.friction_scale) != (cfg.model, cfg.friction_scale):
            self.grid.replace_tires(node_config.make_tires(cfg, self.tir))
        if old.input_timeout_s != cfg.input_timeout_s:
            self.grid.set_input_timeout(cfg.input_timeout_s)
        if old.outputs != cfg.outputs:
            self._set_outputs(cfg)

    # --- inputs --------------------------------------------------------------------------
    def _reject(self, wheel: str, kind: str, message: str) -> None:
        st = self.stats[wheel]
        st.rejected[kind] += 1
        st.reason = message
        if self.on_reject is not None:
            self.on_reject(wheel, kind, message)

    def decode_state(self, raw: bytes):
        """The fields of a serialized wheel state, or None if it does not decode."""
        try:
            return cdr.decode_odometry(raw)
        except cdr.CdrError:
            return None

    def on_state(self, wheel: str, raw: bytes, now_ns: int | None) -> WheelSample | None:
        """A serialized ``nav_msgs/Odometry`` of ``wheel`` received at clock ``now_ns``
        (None: unknown): buffered in the grid, or rejected (None)."""
        fixed = self._layout[wheel].read(raw)
        if fixed is None:          # another layout: decode it in full (and check the frames)
            return self.add_state(wheel, self.decode_state(raw), now_ns)
        self.stats[wheel].received += 1
        return self._add(wheel, fixed[0], fixed[1], cdr.OdometryLayout.I_TWIST, now_ns)

    def on_states(self, wheel: str, raws: list[bytes], now_ns: int | None) -> None:
        """Several serialized states of ``wheel`` that arrived together (taken at one tick).

        Only the newest sample of a substep can ever be used (TireGrid's rule), so of the
        states stamped within one substep only the newest valid one is checked and buffered:
        the older ones are counted as received and superseded, unread. This keeps a
        publisher far faster than the substep from costing a check per message. When any
        of them is not the plain layout, each is handled in arrival order (:meth:`on_state`).
        """
        layout = self._layout[wheel]
        stamps = [layout.stamp(raw) for raw in raws]
        if None in stamps or self.lockstep:
            for raw in raws:
                self.on_state(wheel, raw, now_ns)
            return
        sub = self.grid.substep_ns
        served: set[int] = set()
        skipped = 0
        # newest stamp first; of equal stamps the later arrival (the grid keeps that one)
        for j in sorted(range(len(raws)), key=lambda j: (stamps[j], j), reverse=True):
            k = -(-stamps[j] // sub)
            if k in served:
                skipped += 1
            elif self.on_state(wheel, raws[j], now_ns) is not None:
                served.add(k)
        self.stats[wheel].received += skipped
        self.grid.count_superseded(wheel, skipped)

    def add_state(self, wheel: str, decoded, now_ns: int | None) -> WheelSample | None:
        """As :meth:`on_state`, for a state decoded by :meth:`decode_state`."""
        self.stats[wheel].received += 1
        if decoded is None:
            self._reject(wheel, "undecodable", "undecodable wheel state (not a CDR "
                         "nav_msgs/Odometry)")
            return None
        stamp, frame_id, child, pos, quat, lin, ang = decoded
        cfg = self.cfg
        if frame_id != cfg.world_frame:
            self._reject(wheel, "frame_id", f"header.frame_id {_short(frame_id)} is not the world "
                         f"frame {cfg.world_frame!r}")
            return None
        if child != self._frame[wheel]:
            self._reject(wheel, "child_frame_id", f"child_frame_id {_short(child)} is not "
                         f"{self._frame[wheel]!r}")
            return None
        return self._add(wheel, stamp, np.array([*pos, *quat, *lin, *ang], dtype=np.float64),
                         7, now_ns)

    def _add(self, wheel: str, stamp: int, values: np.ndarray, i_twist: int,
             now_ns: int | None) -> WheelSample | None:
        """A wheel state with the right frames: pose ``values[0:7]``, twist
        ``values[i_twist:i_twist + 6]``."""
        cfg = self.cfg
        # ahead of the model clock: only once there is one (before the first tick a node on
        # /clock may still be at time 0); in lock-step the model time is the clock
        if self.lockstep:
            wall = self._wall_ns()
            self._last_input_wall[wheel] = wall
            if self._waiting_since is None:
                self._waiting_since = wall
            now_ns = self.grid.model_ns
        if now_ns is not None and self.grid.model_ns is not None and \
                stamp - now_ns > self._max_lead_ns:
            self._reject(wheel, "stamp_ahead", f"stamped {(stamp - now_ns) * 1e-9:.6g} s ahead "
                         f"of the clock (max_input_lead_s {cfg.max_input_lead_s:g})")
            return None
        fz = math.nan
        if cfg.load_source == "topic":
            fz = self.load_at(wheel, stamp)
            if fz is None:
                self._reject(wheel, "no_load", f"no prescribed load received yet on "
                             f"wheels/{wheel}/load" if not self._load_stamps[wheel] else
                             f"no prescribed load stamped at or before the state "
                             f"({stamp * 1e-9:.9g} s; the oldest kept is stamped "
                             f"{self._load_stamps[wheel][0] * 1e-9:.9g} s)")
                return None
        row = np.empty(N_SAMPLE)
        verdict = wheel_sample_row(values, i_twist, self._radius[wheel], cfg.road_height, fz,
                                   self._limits, row)
        if verdict:
            exc = rejection(verdict, float(row[0]), values)
            self._reject(wheel, exc.kind, str(exc))
            return None
        sample = WheelSample(stamp, row=row)
        self.grid.add_sample(wheel, sample)
        return sample

    def on_load(self, wheel: str, raw: bytes) -> bool:
        """A serialized ``geometry_msgs/WrenchStamped`` prescribing ``wheel``'s load."""
        try:
            stamp, _, force, _ = cdr.decode_wrench_stamped(raw)
        except cdr.CdrError:
            self._reject(wheel, "undecodable", "undecodable load (not a CDR "
                         "geometry_msgs/WrenchStamped)")
            return False
        return self.set_load(wheel, force[2], stamp)

    def set_load(self, wheel: str, fz: float, stamp_ns: int = 0) -> bool:
        """A prescribed load ``fz`` [N] stamped ``stamp_ns`` [ns] (0: unstamped, it serves
        every state until a newer one comes). It serves the states stamped at or after it,
        up to the next load's stamp, the buffered ones too. A stamp before the newest load's
        starts the loads again (the publisher's clock went back: a restart, a looped bag);
        the same stamp again replaces its load."""
        limit = LIMITS.load_fnomin * self.tir[wheel].FNOMIN
        if not (math.isfinite(fz) and 0.0 <= fz <= limit):
            self._reject(wheel, "load", f"prescribed load {fz!r} N is not a force in "
                         f"[0, {limit:g}] N ({LIMITS.load_fnomin:g} FNOMIN)")
            return False
        stamps, values = self._load_stamps[wheel], self._load_values[wheel]
        if stamps and stamp_ns == stamps[-1]:
            values[-1] = fz
        else:
            if stamps and stamp_ns < stamps[-1]:
                stamps.clear()
                values.clear()
            stamps.append(stamp_ns)
            values.append(fz)
            if len(stamps) > LOAD_BUFFER:
                del stamps[0], values[0]
        # the buffered states stamped at or after it were paired with an older load: it is
        # the newest at or before their stamps now
        ch = self.grid.wheels[wheel]
        for sample in ch.samples[bisect.bisect_left(ch.stamps, stamp_ns):]:
            sample.row[I_FZ] = fz
        return True

    def _load_index(self, wheel: str, stamp_ns: int) -> int:
        """Index of the newest load of ``wheel`` stamped at or before ``stamp_ns`` (-1: none)."""
        return bisect.bisect_right(self._load_stamps[wheel], stamp_ns) - 1

    def load_at(self, wheel: str, stamp_ns: int) -> float | None:
        """The prescribed load [N] of ``wheel`` that serves a state stamped ``stamp_ns``: the
        newest stamped at or before it (None: none)."""
        i = self._load_index(wheel, stamp_ns)
        return self._load_values[wheel][i] if i >= 0 else None

    # --- outputs -------------------------------------------------------------------------
    def advance_to(self, now_ns: int) -> int:
        """Advance the grid (TireGrid.advance_to)."""
        return self.grid.advance_to(now_ns)

    def advance_lockstep(self) -> int:
        """Lock-step: advance as far as every wheel's inputs go (TireGrid.advance_lockstep);
        call it after every input. Returns the substeps run."""
        n = self.grid.advance_lockstep()
        if n:
            self._waiting_since = self._wall_ns()
        return n

    def lockstep_waiting(self) -> tuple[list[str], float]:
        """Lock-step: (wheels whose input for the next substep is missing while another
        wheel's is in, seconds waited since the last step)."""
        missing = self.grid.missing()
        if not missing or self._waiting_since is None:
            return [], 0.0
        return missing, (self._wall_ns() - self._waiting_since) * 1e-9

    def encoded_outputs(self, kinds: dict | None = None):
        """(wheel, {topic kind: bytes}) of every wheel that stepped, at the grid's model time:
        ``wrench`` about the wheel centre in the wheel frame, ``contact_wrench`` in ISO-W
        about the contact point, ``slip`` the SLIP_FIELDS; each kind as the ``outputs``
        parameter says (listed, and in its window of model time). ``kinds``: {wheel: the
        kinds to encode} (a wheel not in it: none); None: all."""
        by_wheel: dict[str, dict] = {}
        for w, kind, raw in self.outputs(kinds):
            by_wheel.setdefault(w, {})[kind] = raw
        yield from by_wheel.items()

    def outputs(self, kinds: dict | None = None) -> list[tuple[str, str, bytes]]:
        """(wheel, kind, bytes) of :meth:`encoded_outputs`, flat: what the node publishes."""
        grid, stamp = self.grid, self.grid.model_ns
        names = []
        rows = self._rows
        for i, (w, ch) in enumerate(grid.wheels.items()):
            if ch.out_row is None or not ch.steps:
                continue
            rows[i] = ch.sample.row
            names.append((i, w))
        if not names:
            return []
        wheels = np.array([i for i, _ in names], dtype=np.int64)
        out = grid.out_rows
        for (_, w), flags in zip(names, out[wheels, O_FLAGS].tolist()):
            if int(flags) & LIMITED:
                self.stats[w].limited += 1
        output_values(out, rows, wheels, stamp * 1e-9, self._values)
        enc = self._encoder
        enc.encode(self._values, wheels, stamp)
        result = []
        last = self._last_window
        for i, w in names:
            want = None if kinds is None else kinds.get(w, ())
            for kind, k, window in self._out_kinds:
                if want is not None and kind not in want:
                    continue
                if window:
                    slot = stamp // window
                    if last.get((w, kind)) == slot:
                        continue
                    last[(w, kind)] = slot
                result.append((w, kind, enc.message(i, k)))
        return result

    # --- diagnostics ---------------------------------------------------------------------
    def _has_next(self, ch) -> bool:
        """Lock-step: the wheel's input for the next substep is in (it waits for others)."""
        g = self.grid
        return bool(ch.stamps) and g.model_ns is not None and \
            ch.stamps[-1] >= g.model_ns + g.substep_ns

    def status(self, wheel: str, now_ns: int, late_ticks: int = 0) -> tuple[int, str, dict]:
        """(level OK/WARN/ERROR, message, key values) of a wheel for ``/diagnostics``."""
        ch = self.grid.wheels[wheel]
        st = self.stats[wheel]
        o = ch.output
        level, msgs = OK, []
        timeout = self.cfg.input_timeout_s
        if self.lockstep:
            missing, waited = self.lockstep_waiting()
            last = self._last_input_wall[wheel]
            if wheel in missing and waited > timeout:
                nxt = self.grid.model_ns + self.grid.substep_ns if self.grid.model_ns \
                    is not None else None
                at = f"model time {nxt * 1e-9:.9g} s" if nxt is not None else "the first step"
                level, msgs = ERROR, [
                    f"lock-step waits for this wheel: no input for {at} after {waited:.3g} s "
                    "while the other wheels' are in (not stepped, never guessed)"]
            elif last is None:
                level, msgs = ERROR, ["no input received"]
            elif (self._wall_ns() - last) * 1e-9 > timeout and not self._has_next(ch):
                level, msgs = WARN, [f"stale input (none in the last {timeout:g} s)"]
            if ch.off_grid:
                level = max(level, WARN)
                msgs.append(f"{ch.off_grid} inputs not stamped on the substep grid "
                            f"({self.grid.substep_s:g} s): lock-step outputs only on it")
        elif not ch.samples and o is None:
            level, msgs = ERROR, ["no input received" if not st.received
                                  else "no valid input received"]
        elif self.grid.is_stale(wheel, now_ns):
            level, msgs = WARN, [f"stale input (none in the last {timeout:g} s)"]
        if st.rejected:
            level = max(level, WARN)
            kinds = ", ".join(f"{k} {n}" for k, n in sorted(st.rejected.items()))
            msgs.append(f"{st.rejected_total} inputs rejected ({kinds}; last: {st.reason})")
        if self.cfg.load_source == "topic" and ch.sample is not None:
            at = ch.sample.stamp_ns
            i = self._load_index(wheel, at)
            served = self._load_stamps[wheel][i] if i >= 0 else 0    # 0: unstamped
            if served and (at - served) * 1e-9 > timeout:
                level = max(level, WARN)
                msgs.append(f"stale load: the state served is {(at - served) * 1e-9:.3g} s "
                            f"newer than its load (input_timeout_s {timeout:g})")
        if ch.model_resets:
            level = max(level, WARN)
            msgs.append(f"{ch.model_resets} tyre resets after a non-finite state")
        if o is not None and o.flags & TIRE_FLAGS["airborne"]:
            level = max(level, WARN)
            msgs.append("airborne")
        if o is not None and o.flags & LIMITED:
            level = max(level, WARN)
            msgs.append(f"input outside the .tir validity ranges ({_flag_names(o.flags & LIMITED)})")
        if late_ticks:
            msgs.append(f"{late_ticks} late ticks")
        if ch.late:
            level = max(level, WARN)
            msgs.append(f"{ch.late} inputs arrived after their time had been stepped")
        if ch.overflow:
            level = max(level, WARN)
            msgs.append(f"{ch.overflow} inputs dropped from a full buffer")
        values = {"received": st.received, "rejected": st.rejected_total,
                  **{f"rejected_{k}": n for k, n in sorted(st.rejected.items())},
                  "superseded": ch.superseded, "dropped": ch.overflow,
                  "tyre_resets": ch.model_resets, "limited_outputs": st.limited,
                  "late_ticks": late_ticks, "clock_jumps": self.grid.clock_jumps,
                  "mode": self.cfg.mode, "restarts": self.grid.restarts,
                  "off_grid_inputs": ch.off_grid,
                  "model_steps": ch.steps, "model_time": self.grid.model_ns,
                  "late_inputs": ch.late, "tir": self.tir[wheel].path}
        if o is not None:
            values.update(fz=f"{o.fz:.1f}", kappa=f"{o.kappa:.4f}", alpha=f"{o.alpha:.4f}",
                          fx=f"{o.fx:.1f}", fy=f"{o.fy:.1f}", mz=f"{o.mz:.2f}",
                          flags=_flag_names(o.flags))
        return level, "; ".join(msgs) or "OK", values
