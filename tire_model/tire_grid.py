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
  sees every sample in time, differs there); late samples are counted.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

from . import frames
from .kinematics import ContactState, contact_from_wheel
from .transient import Tire, TireOutput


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


class TireGrid:
    """Tyres of named wheels advanced together on a fixed substep grid."""

    MAX_SAMPLES = 256

    def __init__(self, tires: dict[str, Tire], substep_s: float, input_timeout_s: float = 0.5,
                 max_catchup_s: float = 1.0):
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
        self.resets = 0

    # --- inputs --------------------------------------------------------------------------
    def add_sample(self, wheel: str, sample: WheelSample) -> None:
        """Buffer an input sample (kept in stamp order; older than needed are dropped)."""
        ch = self.wheels[wheel]
        if self.model_ns is not None and sample.stamp_ns < self.model_ns:
            ch.late += 1     # arrived after its substep ran: it counts from the next one on
        i = bisect.bisect_right(ch.stamps, sample.stamp_ns)
        ch.samples.insert(i, sample)
        ch.stamps.insert(i, sample.stamp_ns)
        if len(ch.samples) > self.MAX_SAMPLES:
            extra = len(ch.samples) - self.MAX_SAMPLES
            del ch.samples[:extra], ch.stamps[:extra]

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
        for ch in self.wheels.values():
            ch.tire.reset()
            ch.output, ch.sample, ch.steps = None, None, 0
        self.model_ns = None
        self.resets += 1

    def advance_to(self, now_ns: int) -> int:
        """Run every substep of the grid up to ``now_ns``; returns how many ran.

        The first call only places the grid. A clock jump (backwards, or forwards by more
        than ``max_catchup``) resets everything, restarts the grid at ``now_ns`` and
        returns -1.
        """
        if self.model_ns is not None and not (
                0 <= now_ns - self.model_ns <= self.max_catchup_ns):
            self.reset()
            self.resets -= 1       # counted by the caller as a jump, not as a user reset
            self.model_ns = now_ns - now_ns % self.substep_ns
            return -1
        if self.model_ns is None:
            self.model_ns = now_ns - now_ns % self.substep_ns
            return 0
        first = min((ch.stamps[0] for ch in self.wheels.values() if ch.stamps), default=None)
        if first is None or first > now_ns:      # nothing to step yet: move the grid along
            self.model_ns = now_ns - now_ns % self.substep_ns
            return 0
        if first > self.model_ns + self.substep_ns:
            self.model_ns = first - first % self.substep_ns
        n = (now_ns - self.model_ns) // self.substep_ns
        dt = self.substep_s
        for k in range(1, n + 1):
            t_k = self.model_ns + k * self.substep_ns
            for ch in self.wheels.values():
                sample = self._select(ch, t_k)
                if sample is None:
                    continue
                ch.output = ch.tire.step(dt, sample.contact)
                ch.sample = sample
                ch.steps += 1
        self.model_ns += n * self.substep_ns
        return n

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
        ch = self.wheels[wheel]
        newest = ch.samples[-1].stamp_ns if ch.samples else None
        return newest is None or now_ns - newest > self.timeout_ns


def sample_from_wheel_state(stamp_ns: int, position, orientation_xyzw, linear, angular,
                            unloaded_radius: float, road_height: float = 0.0,
                            fz: float | None = None) -> WheelSample:
    """A WheelSample from a wheel state as ``nav_msgs/Odometry`` carries it.

    ``position`` [m] and ``orientation_xyzw`` (unit quaternion): the wheel frame in the
    world frame; ``linear`` [m/s] and ``angular`` [rad/s]: velocity of the wheel centre and
    angular velocity of the wheel body, expressed in the wheel frame. Raises ValueError for
    non-finite values, a non-unit quaternion or a spin axis normal to the road.
    """
    values = (*position, *orientation_xyzw, *linear, *angular)
    if not all(math.isfinite(v) for v in values):
        raise ValueError("NaN or infinite value in pose or twist")
    R = frames.quat_to_matrix(*orientation_xyzw)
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
