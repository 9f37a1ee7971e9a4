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
import time
from dataclasses import dataclass, field

import numpy as np

from . import frames
from .jit import njit
from .kinematics import ContactState, contact_rotation, contact_values_c
from .batch import TireBatch
from .transient import (I_FZ, I_PENETRATION, I_PENETRATION_RATE, I_RPC_X, I_RPC_Y, I_RPC_Z,
                        N_INPUT, O_ALPHA, O_ALPHA_T, O_FLAGS, O_FX, O_FY, O_FZ, O_GAMMA_T,
                        O_KAPPA, O_KAPPA_T, O_MCX, O_MCY, O_MCZ, O_MX, O_MY, O_MZ, O_OMEGA,
                        O_PHI_T, O_RE, O_SIGMA_ALPHA, O_SIGMA_KAPPA, O_VX, O_VY, Tire,
                        TireOutput, input_row)


# The values of the node's wheels/<w>/slip array, in order (also its layout label).
SLIP_FIELDS = ("t", "kappa", "alpha", "kappa_t", "alpha_t", "gamma_t", "phi_t", "fz",
               "sigma_kappa", "sigma_alpha", "vx", "vy", "omega", "re", "flags")


def slip_values(o: TireOutput, stamp_ns: int) -> list[float]:
    """The SLIP_FIELDS of an output at model time ``stamp_ns``."""
    return [stamp_ns * 1e-9, o.kappa, o.alpha, o.kappa_t, o.alpha_t, o.gamma_t, o.phi_t, o.fz,
            o.sigma_kappa, o.sigma_alpha, o.vx, o.vy, o.omega, o.re, float(o.flags)]


# A wheel sample as one float row: the tyre's input row (transient.I_*), the world-from-
# wheel rotation (9, rows; NaN: none) and the contact heading x_c in the world (2).
R_WHEEL, R_HEADING = N_INPUT, N_INPUT + 9
N_SAMPLE = N_INPUT + 11


class WheelSample:
    """One input sample: its stamp [ns] and its row (``N_SAMPLE`` floats, see above).

    Built by :func:`sample_from_wheel_state` (compiled), or from a ContactState and the
    world-from-wheel rotation (rows) it came with. ``contact`` and ``wheel_rotation`` give
    the row back as objects.
    """

    __slots__ = ("stamp_ns", "row")

    def __init__(self, stamp_ns: int, contact: ContactState | None = None,
                 wheel_rotation=None, row: np.ndarray | None = None):
        self.stamp_ns = stamp_ns
        if row is None:
            row = np.full(N_SAMPLE, math.nan)
            input_row(contact, row[:N_INPUT])
            if wheel_rotation is not None:
                row[R_WHEEL:R_HEADING] = np.ravel(wheel_rotation)
            row[R_HEADING], row[R_HEADING + 1] = contact.rotation[0][0], contact.rotation[1][0]
        self.row = row

    @property
    def contact(self) -> ContactState:
        r = self.row.tolist()
        fz = r[I_FZ]
        return ContactState(*r[:5], fz=None if math.isnan(fz) else fz,
                            penetration=r[I_PENETRATION],
                            penetration_rate=r[I_PENETRATION_RATE],
                            rotation=contact_rotation(r[R_HEADING], r[R_HEADING + 1]),
                            centre_to_contact=(None if math.isnan(r[I_RPC_X]) else
                                               (r[I_RPC_X], r[I_RPC_Y], r[I_RPC_Z])))

    @property
    def wheel_rotation(self) -> tuple | None:
        r = self.row[R_WHEEL:R_HEADING].tolist()
        return None if math.isnan(r[0]) else (tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]))


@dataclass
class WheelChannel:
    name: str
    tire: Tire
    samples: list[WheelSample] = field(default_factory=list)
    stamps: list[int] = field(default_factory=list)        # stamps of ``samples``
    out_row: np.ndarray | None = None      # the last output row (transient.O_*), or None
    sample: WheelSample | None = None      # the sample used by the last substep
    steps: int = 0
    late: int = 0                          # samples that arrived after their substep ran
    superseded: int = 0                    # samples replaced by a newer one in their substep
    overflow: int = 0                      # samples dropped from a full buffer
    model_resets: int = 0                  # resets of this tyre after a non-finite state
    fresh: bool = True                     # the next substep is this tyre's first (length 0)
    off_grid: int = 0                      # lock-step: samples not stamped on the grid

    @property
    def output(self) -> TireOutput | None:
        """The last output (None: none yet, or the tyre was reset)."""
        if self.out_row is None:
            return None
        return TireOutput.from_row(self.out_row, self.sample.contact.rotation)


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
        the first served step. Its seconds: ``warm_up_s``."""
        t0 = time.perf_counter()
        self._chans = list(self.wheels.values())
        self._batch = TireBatch([ch.tire for ch in self._chans])
        self._inputs = np.zeros((1, len(self._chans), N_INPUT))
        # each wheel's last output row (transient.O_*; the batch's, rewritten when it steps)
        self.out_rows = self._batch.out
        for i, ch in enumerate(self._chans):
            p = ch.tire.params
            input_row(ContactState(vx=10.0, vy=0.0, omega=10.0 / p.UNLOADED_RADIUS,
                                   gamma=0.0, yaw_rate=0.0, fz=p.FNOMIN), self._inputs[0, i])
        self._batch.advance(self._inputs, np.ones((1, len(self._chans)), dtype=np.bool_), 0.0)
        self._batch.reset()
        self.warm_up_s = time.perf_counter() - t0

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
        if self.model_ns is not None and stamp <= self.model_ns:
            # arrived after its substep (the one ending at or after its stamp) ran, or was
            # passed by: it counts from the next one on
            ch.late += 1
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

    def count_superseded(self, wheel: str, n: int) -> None:
        """``n`` samples of ``wheel`` dropped unread before reaching the buffer, because a
        newer one of their substep was buffered (counted as superseded)."""
        self.wheels[wheel].superseded += n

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
            ch.out_row, ch.sample, ch.steps, ch.fresh = None, None, 0, True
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
                inputs[k - 1, i] = sample.row[:N_INPUT]
                active[k - 1, i] = True
                last[i] = sample
        b.fresh[:] = [ch.fresh for ch in chans]
        steps, resets = b.stepped.tolist(), b.resets.tolist()
        b.advance(inputs, active, self.substep_s)
        # the bookkeeping as Python numbers: numpy scalars would cost more than the model
        stepped, reset, fresh = b.stepped.tolist(), b.resets.tolist(), b.fresh.tolist()
        failed = np.isnan(b.out[:, O_FX]).tolist()
        for i, ch in enumerate(chans):
            if last[i] is None:
                continue
            ch.steps += stepped[i] - steps[i]
            ch.model_resets += reset[i] - resets[i]
            ch.fresh = fresh[i]
            if failed[i]:       # its last step left the reals: reset, no output
                ch.out_row, ch.sample = None, None
            else:               # the batch's row: rewritten only when the wheel steps again
                ch.out_row, ch.sample = self.out_rows[i], last[i]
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

# Verdicts of :func:`wheel_sample_row`: 0 accepted, else the rule broken (its InputRejected
# kind is REJECT_KINDS[verdict]).
(NON_FINITE, BEYOND, TOO_FAST, SPINNING, NOT_UNIT, INCLINED,
 BELOW_ROAD) = range(1, 8)
REJECT_KINDS = ("", "non_finite", "position", "speed", "spin", "quaternion", "inclination",
                "position")


def limits_row(limits: InputLimits = LIMITS) -> np.ndarray:
    """The limits as the float row :func:`wheel_sample_row` takes."""
    return np.array([limits.position_m, limits.speed_mps, limits.spin_radps,
                     math.sin(math.radians(limits.inclination_deg))])


@njit
def wheel_sample_row(v, i_twist, unloaded_radius, road_height, fz, lim, row):
    """Check a wheel state and turn it into a sample row (``N_SAMPLE`` floats); returns 0,
    or the index in ``REJECT_KINDS`` of the rule it breaks, with the offending value in
    ``row[0]``.

    ``v[0:3]`` position [m] and ``v[3:7]`` orientation (quaternion xyzw) of the wheel frame
    in the world frame; ``v[i_twist:i_twist + 3]`` velocity of the wheel centre [m/s] and
    ``v[i_twist + 3:i_twist + 6]`` angular velocity of the wheel body [rad/s], both in the
    wheel frame (as ``nav_msgs/Odometry`` carries them). ``fz`` [N]: prescribed load, NaN
    for the load from the penetration. ``lim``: :func:`limits_row`.
    """
    px, py, pz = v[0], v[1], v[2]
    lin = (v[i_twist], v[i_twist + 1], v[i_twist + 2])
    ang = (v[i_twist + 3], v[i_twist + 4], v[i_twist + 5])
    for j in range(7):
        if not math.isfinite(v[j]):
            return NON_FINITE
    for j in range(6):
        if not math.isfinite(v[i_twist + j]):
            return NON_FINITE
    reach = max(abs(px), abs(py), abs(pz))
    if reach > lim[0]:
        row[0] = reach
        return BEYOND
    speed = math.sqrt(lin[0] * lin[0] + lin[1] * lin[1] + lin[2] * lin[2])
    if speed > lim[1]:
        row[0] = speed
        return TOO_FAST
    spin = math.sqrt(ang[0] * ang[0] + ang[1] * ang[1] + ang[2] * ang[2])
    if spin > lim[2]:
        row[0] = spin
        return SPINNING
    n2, R = frames.quat_rows_c(v[3], v[4], v[5], v[6])
    if not frames.quat_is_unit_c(n2):
        row[0] = math.sqrt(n2)
        return NOT_UNIT
    sin_g = R[2][1]                  # spin axis (wheel y) . road normal
    if abs(sin_g) > lim[3]:
        row[0] = math.degrees(math.asin(max(-1.0, min(1.0, sin_g))))
        return INCLINED
    if pz < road_height:             # penetration beyond the unloaded radius
        row[0] = pz - road_height
        return BELOW_ROAD
    vw = frames.rotate_c(R, lin)
    ww = frames.rotate_c(R, ang)
    c = contact_values_c(px, py, pz, R[0][1], R[1][1], R[2][1], vw[0], vw[1], vw[2],
                         ww[0], ww[1], ww[2], unloaded_radius, road_height)
    for j in range(5):
        row[j] = c[j]
    row[I_FZ] = fz
    row[I_PENETRATION] = c[5]
    row[I_PENETRATION_RATE] = c[6]
    row[I_RPC_X], row[I_RPC_Y], row[I_RPC_Z] = c[9], c[10], c[11]
    for a in range(3):
        for b in range(3):
            row[R_WHEEL + 3 * a + b] = R[a][b]
    row[R_HEADING], row[R_HEADING + 1] = c[7], c[8]
    return 0


def rejection(verdict: int, value: float, v, limits: InputLimits = LIMITS) -> InputRejected:
    """The InputRejected of a verdict of :func:`wheel_sample_row` (``value``: its row[0],
    ``v`` the values it checked)."""
    kind = REJECT_KINDS[verdict]
    text = {
        NON_FINITE: lambda: "NaN or infinite value in pose or twist",
        BEYOND: lambda: f"wheel position {tuple(float(x) for x in v[0:3])} m is beyond "
                        f"{limits.position_m:g} m",
        TOO_FAST: lambda: f"wheel centre speed {value:.6g} m/s is above "
                          f"{limits.speed_mps:g} m/s",
        SPINNING: lambda: f"wheel angular velocity {value:.6g} rad/s is above "
                          f"{limits.spin_radps:g} rad/s",
        NOT_UNIT: lambda: f"orientation quaternion has norm {value:.6g}, not 1",
        INCLINED: lambda: f"spin axis inclined {value:.4g} deg to the road plane, beyond "
                          f"+-{limits.inclination_deg:g} deg",
        BELOW_ROAD: lambda: f"wheel centre {value:.6g} m below the road surface",
    }[verdict]
    return InputRejected(kind, text())


def sample_from_wheel_state(stamp_ns: int, position, orientation_xyzw, linear, angular,
                            unloaded_radius: float, road_height: float = 0.0,
                            fz: float | None = None, limits: InputLimits = LIMITS
                            ) -> WheelSample:
    """A WheelSample from a wheel state as ``nav_msgs/Odometry`` carries it
    (:func:`wheel_sample_row`).

    ``position`` [m] and ``orientation_xyzw`` (unit quaternion): the wheel frame in the
    world frame; ``linear`` [m/s] and ``angular`` [rad/s]: velocity of the wheel centre and
    angular velocity of the wheel body, expressed in the wheel frame. Raises InputRejected
    (a ValueError) for non-finite values, a non-unit quaternion, or an input outside
    ``limits``, or a wheel centre below the road surface.
    """
    v = np.array([*position, *orientation_xyzw, *linear, *angular], dtype=np.float64)
    row = np.empty(N_SAMPLE)
    kind = wheel_sample_row(v, 7, float(unloaded_radius), float(road_height),
                            math.nan if fz is None else float(fz), limits_row(limits), row)
    if kind:
        raise rejection(kind, float(row[0]), v, limits)
    return WheelSample(int(stamp_ns), row=row)


# The values the outputs of a wheel carry (OUTPUT_VALUES floats a wheel, in this order):
# the wrench about the wheel centre in the wheel frame (force, moment), the contact wrench
# in ISO-W about the contact point (force, moment), and the SLIP_FIELDS.
V_WRENCH, V_CONTACT, V_SLIP = 0, 6, 12
N_VALUES = 12 + len(SLIP_FIELDS)
_SLIP_SLOTS = (O_KAPPA, O_ALPHA, O_KAPPA_T, O_ALPHA_T, O_GAMMA_T, O_PHI_T, O_FZ,
               O_SIGMA_KAPPA, O_SIGMA_ALPHA, O_VX, O_VY, O_OMEGA, O_RE, O_FLAGS)


@njit
def output_values(out, rows, wheels, t_s, dest):
    """For each wheel i in ``wheels``: its output row ``out[i]`` (transient.O_*) and the
    sample row it was computed from ``rows[i]`` into ``dest[i]`` (the layout above; ``t_s``
    [s] is the slip array's time).

    The wheel-frame wrench: contact axes -> world (the contact frame's rotation) -> wheel
    frame (the inverse of the wheel's rotation); the moment is about the wheel centre, the
    origin of the wheel frame.
    """
    for i in wheels:
        o, r, d = out[i], rows[i], dest[i]
        xcx, xcy = r[R_HEADING], r[R_HEADING + 1]
        Rc = ((xcx, -xcy, 0.0), (xcy, xcx, 0.0), (0.0, 0.0, 1.0))
        Rw = ((r[R_WHEEL], r[R_WHEEL + 1], r[R_WHEEL + 2]),
              (r[R_WHEEL + 3], r[R_WHEEL + 4], r[R_WHEEL + 5]),
              (r[R_WHEEL + 6], r[R_WHEEL + 7], r[R_WHEEL + 8]))
        f = frames.rotate_t_c(Rw, frames.rotate_c(Rc, (o[O_FX], o[O_FY], o[O_FZ])))
        m = frames.rotate_t_c(Rw, frames.rotate_c(Rc, (o[O_MCX], o[O_MCY], o[O_MCZ])))
        d[V_WRENCH], d[V_WRENCH + 1], d[V_WRENCH + 2] = f
        d[V_WRENCH + 3], d[V_WRENCH + 4], d[V_WRENCH + 5] = m
        d[V_CONTACT], d[V_CONTACT + 1], d[V_CONTACT + 2] = o[O_FX], o[O_FY], o[O_FZ]
        d[V_CONTACT + 3], d[V_CONTACT + 4], d[V_CONTACT + 5] = o[O_MX], o[O_MY], o[O_MZ]
        d[V_SLIP] = t_s
        for j in range(len(_SLIP_SLOTS)):
            d[V_SLIP + 1 + j] = o[_SLIP_SLOTS[j]]


def wheel_frame_wrench(output: TireOutput, sample: WheelSample):
    """(force, moment about the wheel centre) of ``output`` in the wheel frame of ``sample``
    (as :func:`output_values`)."""
    Rw = sample.wheel_rotation
    force = frames.rotate_t(Rw, frames.rotate(output.rotation, output.force))
    moment = frames.rotate_t(Rw, frames.rotate(output.rotation, output.moment_centre))
    return force, moment
