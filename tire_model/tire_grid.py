"""A set of tyres served on a fixed model-time grid: what the node runs, without ROS.

:class:`TireGrid` owns one :class:`~tire_model.transient.Tire` per wheel, buffers the
inputs each wheel receives (stamped in nanoseconds), and advances all tyres to a given
time in fixed substeps. The ROS node calls it from its timer; ``tire-bag replay`` calls it
with message stamps and reproduces the node bit for bit.

Rules (README "Timing"):

- model time runs on the grid k * substep (absolute, from time 0), so a late or dropped
  tick loses no model time: the next tick runs all the substeps it missed;
- the input of the substep ending at t is the newest sample stamped <= t (zero-order hold
  between samples); a wheel with no such sample yet is not stepped and has no output;
- a clock jump backwards, or forwards by more than ``max_catchup`` (a simulation that was
  paused or started at a later time), resets every tyre and the grid instead of
  integrating through the gap with stale inputs; substeps before any wheel has an input
  are skipped;
- a wheel whose newest sample is older than ``input_timeout`` is stale: it keeps stepping
  with that sample (the tyre holds its last condition) and is reported stale;
- a sample that arrives after the model time passed its stamp is late: the substeps already
  run cannot be redone, so it counts from the next one on (and an offline replay, which
  sees every sample in time, differs there); late samples are counted;
- of the samples that fall in one substep (k - 1) * substep < stamp <= k * substep only the
  newest can ever be used, so an older one there is dropped (counted as superseded): a
  publisher faster than the substep cannot grow the buffer. When the buffer is full anyway,
  the sample stamped furthest ahead is dropped, so samples stamped in the future can never
  push out the ones the next substeps need;
- a tyre whose state or output would become NaN or infinite is reset (undeflected) and
  counted, never published;
- a wheel's first substep (after start-up or a reset) has length zero: the undeflected tyre
  evaluated at that substep's input. So the first input produces an output at its own
  substep, and the next substep holds the input between two real samples;
- lock-step (``lockstep=True``, README "Co-simulation"): the grid advances only by
  :meth:`TireGrid.advance_lockstep`, to the latest substep end every wheel has an input for
  (a sample stamped at or after it); the clock plays no part. A wheel's sample stamped
  before its newest one is a restart of the client's simulation: tyres, grid and buffers
  are reset.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from . import frames
from .kinematics import ContactState, contact_from_wheel
from .batch import TireBatch
from .transient import N_INPUT, O_FX, Tire, TireOutput, input_row


# The values of the node's wheels/<w>/slip array, in order (also its layout label).
SLIP_FIELDS = ("t", "kappa", "alpha", "kappa_t", "alpha_t", "gamma_t", "phi_t", "fz",
               "sigma_kappa", "sigma_alpha", "vx", "vy", "omega", "re", "flags")


def slip_values(o: TireOutput, stamp_ns: int) -> list[float]:
    """The SLIP_FIELDS of an output at model time ``stamp_ns``."""
    return [stamp_ns * 1e-9, o.kappa, o.alpha, o.kappa_t, o.alpha_t, o.gamma_t, o.phi_t, o.fz,
            o.sigma_kappa, o.sigma_alpha, o.vx, o.vy, o.omega, o.re, float(o.flags)]


@dataclass
class WheelSample:
    """One input sample: contact state, the world-from-wheel rotation (rows) it came with."""

    stamp_ns: int
    contact: ContactState
    wheel_rotation: tuple | None = None


@dataclass
class WheelChannel:
    name: str
    tire: Tire
    samples: list[WheelSample] = field(default_factory=list)
    stamps: list[int] = field(default_factory=list)        # stamps of ``samples``
    output: TireOutput | None = None
    sample: WheelSample | None = None      # the sample used by the last substep
    steps: int = 0
    late: int = 0                          # samples that arrived after their substep ran
    superseded: int = 0                    # samples replaced by a newer one in their substep
    overflow: int = 0                      # samples dropped from a full buffer
    model_resets: int = 0                  # resets of this tyre after a non-finite state
    fresh: bool = True                     # the next substep is this tyre's first (length 0)
    off_grid: int = 0                      # lock-step: samples not stamped on the grid


class TireGrid:
    """Tyres of named wheels advanced together on a fixed substep grid."""

    MAX_SAMPLES = 256

    def __init__(self, tires: dict[str, Tire], substep_s: float, input_timeout_s: float = 0.5,
                 max_catchup_s: float = 1.0, lockstep: bool = False):
        if not substep_s > 0.0:
            raise ValueError(f"substep must be positive, is {substep_s}")
        self.substep_ns = int(round(substep_s * 1e9))
        if self.substep_ns <= 0:
            raise ValueError(f"substep {substep_s} s is below 1 ns")
        self.substep_s = self.substep_ns * 1e-9
        self.timeout_ns = int(round(input_timeout_s * 1e9))
        self.max_catchup_ns = int(round(max_catchup_s * 1e9))
        self.wheels = {name: WheelChannel(name, t) for name, t in tires.items()}
        self.model_ns: int | None = None
        self.resets = 0            # resets asked for (reset, replace_tires)
        self.clock_jumps = 0       # resets by a clock jump (advance_to returned -1)
        self.lockstep = lockstep
        self.restarts = 0          # lock-step: resets by a sample stamped back in time
        self._warm_up()

    def _warm_up(self) -> None:
        """Stack the tyres into the batched core (tire_model.batch) and step them once with
        it, then reset: the compiled code is compiled or loaded from the cache now, not on
        the first served step."""
        self._chans = list(self.wheels.values())
        self._batch = TireBatch([ch.tire for ch in self._chans])
        self._inputs = np.zeros((1, len(self._chans), N_INPUT))
        for i, ch in enumerate(self._chans):
            p = ch.tire.params
            input_row(ContactState(vx=10.0, vy=0.0, omega=10.0 / p.UNLOADED_RADIUS,
                                   gamma=0.0, yaw_rate=0.0, fz=p.FNOMIN), self._inputs[0, i])
        self._batch.advance(self._inputs, np.ones((1, len(self._chans)), dtype=np.bool_), 0.0)
        self._batch.reset()

    # --- inputs --------------------------------------------------------------------------
    def add_sample(self, wheel: str, sample: WheelSample) -> None:
        """Buffer an input sample (kept in stamp order; see the module's rules)."""
        ch = self.wheels[wheel]
        stamp = sample.stamp_ns
        if self.lockstep:
            if stamp % self.substep_ns:
                ch.off_grid += 1
            if ch.stamps and stamp < ch.stamps[-1]:
                self._restart()     # the client's simulation started again, earlier
        if self.model_ns is not None and stamp < self.model_ns:
            ch.late += 1     # arrived after its substep ran: it counts from the next one on
        i = bisect.bisect_right(ch.stamps, stamp)
        # the substep this sample serves first: the one ending at ceil(stamp / substep)
        k = -(-stamp // self.substep_ns)
        if i > 0 and -(-ch.stamps[i - 1] // self.substep_ns) == k:
            ch.samples[i - 1], ch.stamps[i - 1] = sample, stamp      # newer in the same substep
            ch.superseded += 1
            return
        if i < len(ch.stamps) and -(-ch.stamps[i] // self.substep_ns) == k:
            ch.superseded += 1                                       # an even newer one is in
            return
        ch.samples.insert(i, sample)
        ch.stamps.insert(i, stamp)
        if len(ch.samples) > self.MAX_SAMPLES:
            del ch.samples[-1], ch.stamps[-1]        # the one furthest ahead
            ch.overflow += 1

    def _select(self, ch: WheelChannel, t_ns: int) -> WheelSample | None:
        """Newest sample stamped <= t_ns; drops the ones before it (no longer needed)."""
        i = bisect.bisect_right(ch.stamps, t_ns) - 1
        if i < 0:
            return None
        if i > 0:
            del ch.samples[:i], ch.stamps[:i]
        return ch.samples[0]

    # --- time ----------------------------------------------------------------------------
    def reset(self) -> None:
        """Undeflected tyres, no model time; buffered inputs are kept."""
        self._reset()
        self.resets += 1

    def _reset(self) -> None:
        for ch in self.wheels.values():
            ch.tire.reset()
            ch.output, ch.sample, ch.steps, ch.fresh = None, None, 0, True
        self.model_ns = None

    def _restart(self) -> None:
        """Lock-step restart: reset, and forget the samples of the previous run."""
        self._reset()
        for ch in self.wheels.values():
            ch.samples.clear()
            ch.stamps.clear()
        self.restarts += 1

    def replace_tires(self, tires: dict[str, Tire]) -> None:
        """New tyres for the wheels (e.g. changed friction); they start undeflected, the
        buffered inputs are kept. Counted as a reset."""
        if set(tires) != set(self.wheels):
            raise ValueError(f"tires for {sorted(tires)}, expected {sorted(self.wheels)}")
        for name, tire in tires.items():
            self.wheels[name].tire = tire
        self._warm_up()
        self.reset()

    def set_input_timeout(self, seconds: float) -> None:
        """Input older than this [s] is stale (rounded to ns as in the constructor)."""
        self.timeout_ns = int(round(seconds * 1e9))

    def _floor(self, t_ns: int) -> int:
        return t_ns - t_ns % self.substep_ns

    def advance_to(self, now_ns: int) -> int:
        """Run every substep of the grid up to ``now_ns``; returns how many ran.

        Before any tyre has stepped, the grid starts at the substep of the first buffered
        sample (the one ending at or after its stamp), but never before a time the grid was
        already placed at, and on the very first call at most ``max_catchup`` back. A clock
        jump (backwards, or forwards by more than ``max_catchup``) resets everything,
        restarts the grid at ``now_ns`` and returns -1.
        """
        if self.model_ns is not None and not (
                0 <= now_ns - self.model_ns <= self.max_catchup_ns):
            self._reset()
            self.clock_jumps += 1
            self.model_ns = self._floor(now_ns)
            return -1
        if all(ch.fresh for ch in self.wheels.values()):   # nothing has stepped yet
            first = min((ch.stamps[0] for ch in self.wheels.values() if ch.stamps),
                        default=None)
            if first is None or first > now_ns:    # nothing to step yet: move the grid along
                self.model_ns = self._floor(now_ns)
                return 0
            lower = (self._floor(now_ns) - self._floor(self.max_catchup_ns)
                     if self.model_ns is None else self.model_ns)
            # the substep serving ``first`` ends at ceil(first / substep) * substep
            self.model_ns = max(lower, (-(-first // self.substep_ns) - 1) * self.substep_ns)
        return self._run((now_ns - self.model_ns) // self.substep_ns)

    def _run(self, n: int) -> int:
        """Run the next ``n`` substeps from the model time: the inputs each wheel's substeps
        use are gathered here, then one compiled call (tire_model.batch) steps all."""
        if n <= 0:
            self.model_ns += max(n, 0) * self.substep_ns
            return n
        chans, b = self._chans, self._batch
        if self._inputs.shape[0] < n:
            self._inputs = np.zeros((n, len(chans), N_INPUT))
        inputs = self._inputs[:n]
        active = np.zeros((n, len(chans)), dtype=np.bool_)
        last: list[WheelSample | None] = [None] * len(chans)
        for k in range(1, n + 1):
            t_k = self.model_ns + k * self.substep_ns
            for i, ch in enumerate(chans):
                sample = self._select(ch, t_k)
                if sample is None:
                    continue
                if sample is not last[i]:
                    input_row(sample.contact, inputs[k - 1, i])
                else:
                    inputs[k - 1, i] = inputs[k - 2, i]
                active[k - 1, i] = True
                last[i] = sample
        for i, ch in enumerate(chans):
            b.fresh[i] = ch.fresh
        steps, resets = b.stepped.copy(), b.resets.copy()
        b.advance(inputs, active, self.substep_s)
        for i, ch in enumerate(chans):
            if last[i] is None:
                continue
            ch.steps += int(b.stepped[i] - steps[i])
            ch.model_resets += int(b.resets[i] - resets[i])
            ch.fresh = bool(b.fresh[i])
            if math.isnan(b.out[i, O_FX]):   # its last step left the reals: reset, no output
                ch.output, ch.sample = None, None
            else:
                ch.output = TireOutput.from_row(b.out[i], last[i].contact.rotation)
                ch.sample = last[i]
        self.model_ns += n * self.substep_ns
        return n

    # --- lock-step -----------------------------------------------------------------------
    def lockstep_ready_ns(self) -> int | None:
        """The latest substep end every wheel has input for (a sample stamped at or after
        it), or None if a wheel has no sample."""
        if not all(ch.stamps for ch in self.wheels.values()):
            return None
        return self._floor(min(ch.stamps[-1] for ch in self.wheels.values()))

    def advance_lockstep(self) -> int:
        """Lock-step: run every substep all wheels have input for; returns how many ran.

        A gap of more than ``max_catchup`` after the model time is a new start: the tyres
        are reset (counted in ``clock_jumps``), the samples before the gap dropped, and the
        grid restarts at the first substep after it.
        """
        t = self.lockstep_ready_ns()
        if t is None or (self.model_ns is not None and t <= self.model_ns):
            return 0
        if self.model_ns is not None and t - self.model_ns > self.max_catchup_ns:
            self._reset()
            self.clock_jumps += 1
            for ch in self.wheels.values():
                i = bisect.bisect_right(ch.stamps, t - self.substep_ns)
                del ch.samples[:i], ch.stamps[:i]
            self.model_ns = t - self.substep_ns
            return self._run(1)
        return self.advance_to(t)

    def missing(self) -> list[str]:
        """Lock-step: the wheels without input for the next substep while another wheel
        has it (the grid waits for them)."""
        nxt = (self.model_ns + self.substep_ns if self.model_ns is not None
               else min((ch.stamps[0] for ch in self.wheels.values() if ch.stamps),
                        default=None))
        if nxt is None:
            return []
        lacking = [not ch.stamps or ch.stamps[-1] < nxt for ch in self.wheels.values()]
        if all(lacking):
            return []
        return [w for w, m in zip(self.wheels, lacking) if m]

    def ready_ns(self, now_ns: int) -> int | None:
        """The latest time every wheel with recent input has samples for: advancing to it
        uses no sample that is still to come (inputs of one wheel arrive in stamp order).
        None if no wheel has fresh input or that time is not past the model time."""
        if self.model_ns is None:
            return None
        newest = [ch.stamps[-1] for ch in self.wheels.values()
                  if ch.stamps and now_ns - ch.stamps[-1] <= self.timeout_ns]
        if not newest:
            return None
        t = min(min(newest), now_ns)
        return t if t >= self.model_ns + self.substep_ns else None

    def is_stale(self, wheel: str, now_ns: int) -> bool:
        """No sample stamped within ``input_timeout`` before ``now_ns`` (samples stamped after
        ``now_ns`` say nothing about the input being fresh now)."""
        ch = self.wheels[wheel]
        i = bisect.bisect_right(ch.stamps, now_ns) - 1
        return i < 0 or now_ns - ch.stamps[i] > self.timeout_ns


class InputRejected(ValueError):
    """A wheel input that is not used; ``kind`` names the rule (README "Input limits")."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class InputLimits:
    """Physical plausibility limits of a wheel input; outside them it is rejected, never
    clamped (a clamped pose or speed would be a made-up input). The values bound what a road
    vehicle's wheel can do with wide margins, and keep every number the model computes
    finite."""

    position_m: float = 1e7          # |x|, |y|, |z| of the wheel centre in the world frame
    speed_mps: float = 150.0         # |velocity of the wheel centre|, 540 km/h
    spin_radps: float = 1000.0       # |angular velocity| of the wheel body
    inclination_deg: float = 60.0    # |camber|: spin axis at least 30 deg from the normal
    load_fnomin: float = 10.0        # prescribed load <= this x FNOMIN [N]


LIMITS = InputLimits()


def sample_from_wheel_state(stamp_ns: int, position, orientation_xyzw, linear, angular,
                            unloaded_radius: float, road_height: float = 0.0,
                            fz: float | None = None, limits: InputLimits = LIMITS
                            ) -> WheelSample:
    """A WheelSample from a wheel state as ``nav_msgs/Odometry`` carries it.

    ``position`` [m] and ``orientation_xyzw`` (unit quaternion): the wheel frame in the
    world frame; ``linear`` [m/s] and ``angular`` [rad/s]: velocity of the wheel centre and
    angular velocity of the wheel body, expressed in the wheel frame. Raises InputRejected
    (a ValueError) for non-finite values, a non-unit quaternion, or an input outside
    ``limits``, or a wheel centre below the road surface.
    """
    if not all(map(math.isfinite, (*position, *orientation_xyzw, *linear, *angular))):
        raise InputRejected("non_finite", "NaN or infinite value in pose or twist")
    if max(map(abs, position)) > limits.position_m:
        raise InputRejected("position", f"wheel position {tuple(position)} m is beyond "
                            f"{limits.position_m:g} m")
    speed = math.hypot(*linear)
    if speed > limits.speed_mps:
        raise InputRejected("speed", f"wheel centre speed {speed:.6g} m/s is above "
                            f"{limits.speed_mps:g} m/s")
    spin = math.hypot(*angular)
    if spin > limits.spin_radps:
        raise InputRejected("spin", f"wheel angular velocity {spin:.6g} rad/s is above "
                            f"{limits.spin_radps:g} rad/s")
    try:
        R = frames.quat_to_matrix(*orientation_xyzw)
    except ValueError as exc:
        raise InputRejected("quaternion", str(exc)) from None
    sin_g = R[2][1]                  # spin axis (wheel y) . road normal
    if abs(sin_g) > math.sin(math.radians(limits.inclination_deg)):
        gamma = math.degrees(math.asin(max(-1.0, min(1.0, sin_g))))
        raise InputRejected("inclination", f"spin axis inclined {gamma:.4g} deg to the road "
                            f"plane, beyond +-{limits.inclination_deg:g} deg")
    if position[2] < road_height:        # penetration beyond the unloaded radius
        raise InputRejected("position", f"wheel centre {position[2] - road_height:.6g} m "
                            "below the road surface")
    cs = contact_from_wheel(position, R, frames.rotate(R, linear), frames.rotate(R, angular),
                            unloaded_radius, road_height)
    if fz is not None:
        cs.fz = fz
    return WheelSample(int(stamp_ns), cs, R)


def wheel_frame_wrench(output: TireOutput, sample: WheelSample):
    """(force, moment about the wheel centre) of ``output`` in the wheel frame of ``sample``.

    Contact axes -> world (the contact frame's rotation) -> wheel frame (the inverse of the
    wheel's rotation); the moment is about the wheel centre, the origin of the wheel frame.
    """
    Rw = sample.wheel_rotation
    force = frames.rotate_t(Rw, frames.rotate(output.rotation, output.force))
    moment = frames.rotate_t(Rw, frames.rotate(output.rotation, output.moment_centre))
    return force, moment
