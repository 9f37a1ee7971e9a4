"""Transient single-contact-point tyre (report section 3) and the :class:`Tire` object.

States (report eq. 11, 14, 16, 18; ISO-W, z up):

- ``u``       longitudinal deflection [m]:   du/dt     = -V_sx - |V_x| u / sigma_kappa
- ``v_alpha`` lateral deflection [m]:        dv_a/dt   = V_y - |V_x| v_a / sigma_alpha
- ``v_gamma`` camber deflection [m rad]:     dv_g/dt   = |V_x| gamma - |V_x| v_g / sigma_alpha
- ``v_phi``   spin deflection [m rad]:       dv_p/dt   = |V_x| phi - |V_x| v_p / sigma_alpha

``v_gamma`` and ``v_phi`` are eq. 16 and 18 multiplied by C_Fa / C_Fg and C_Fa / C_Fp: the
stiffness ratio cancels in eq. 21-22, and this form stays defined for a tyre without camber
thrust. Transient slips (eq. 19-22): kappa' = u / sigma_kappa, tan(alpha') = v_alpha /
sigma_alpha, gamma' = v_gamma / sigma_alpha, phi' = v_phi / sigma_alpha; they feed the
steady-state Magic Formula. phi' drives the MF 6.x turn-slip terms when USE_MODE asks for
turn slip (units digit 5); otherwise it is reported, not used.

Integration: each ODE is dx/dt = a(t) - b x with b = |V_x| / sigma >= 0 frozen over the
step and the input a(t) linear between the previous and the current sample (or, with
``input_hold='zero_order'``, held at the current one); its exact
solution (the exponential integrator below) is exact for constant slip, unconditionally
stable for any step and any speed, and needs no division by V_x: standstill and
reversing are ordinary inputs.

Low speed (|V_x| < VXLOW):

- damping, report eq. 23-24: D_low = k_vlow (1 + cos(pi |V_x| / VXLOW)) / 2 with
  k_vlow = 770 N s/m by default (the report's 385 (1 + cos); ``low_speed_damping``); it adds D_low V_y / |C_Fa| to tan(alpha')
  and - D_low V_sx / C_Fk to kappa'. It may reduce a transient slip to zero but never
  reverses its sign: it damps the carcass, it does not push it the other way;
- sliding limit: at standstill nothing relaxes the deflection (b = 0), so it integrates
  the slip velocity like a spring. The contact slides once the spring force reaches the
  friction limit, so |kappa'| <= mu_x Fz / K_xk and |tan alpha'| <= mu_y Fz / |K_ya|,
  a limit that widens as 1 / (1 - |V_x| / VXLOW) and is gone at VXLOW. Noise on the
  inputs at standstill therefore never integrates into growing forces.

Code: :func:`step_wheel` is the step, compiled (tire_model.jit); it works on one wheel's
rows of float arrays (coefficients, settings, state, input, output; the slots are named by
the ``S_*``, ``I_*``, ``O_*``, ``G_*`` constants below). :class:`Tire` is one wheel for
scripts and tests; :mod:`tire_model.batch` advances many wheels over many substeps in one
compiled call of the same function.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from math import atan, cos, exp, expm1, isnan, sin
from typing import NamedTuple

import numpy as np

from . import frames, jit, magic_formula as mf, relaxation
from .coefficients import *  # noqa: F401,F403  (the slot of every coefficient)
from .jit import kernel
from .kinematics import ContactState, kinematic_slips, spin_slip_rate_term
from .tire_properties import TireParameters
from .vertical import _free_radius, _vertical_force_61, _vertical_force_62

K_VLOW = 770.0          # N s/m, low-speed damping at standstill (report eq. 23: 2 x 385)

# Flags of TireOutput beyond the Magic Formula's FLAGS bits.
AIRBORNE, LOW_SPEED_DAMPING, SLIDING_LIMIT = 64, 128, 256
TIRE_FLAGS = {**mf.FLAGS, "airborne": AIRBORNE, "low_speed_damping": LOW_SPEED_DAMPING,
              "sliding_limit": SLIDING_LIMIT}
NAN = math.nan

# Slots of a wheel's settings row (G_), state row (S_), input row (I_) and output row (O_).
G_STEADY, G_NONLINEAR, G_FORM, G_C_FX, G_C_FY, G_PRESSURE, G_DPI, G_K_VLOW, G_ZOH = range(9)
N_SETTINGS = 9
(S_U, S_V_ALPHA, S_V_GAMMA, S_V_PHI, S_A0, S_A1, S_A2, S_A3, S_HAS_PREV, S_KAPPA_SLIDE,
 S_ALPHA_SLIDE, S_TIME, S_SIGMA_ALPHA, S_FX, S_FY) = range(15)
N_STATE = 15
# input: ContactState; FZ NaN = from the penetration, RPC_* NaN = straight down
(I_VX, I_VY, I_OMEGA, I_GAMMA, I_YAW_RATE, I_FZ, I_PENETRATION, I_PENETRATION_RATE,
 I_RPC_X, I_RPC_Y, I_RPC_Z) = range(11)
N_INPUT = 11
OUTPUT_FIELDS = ("fx", "fy", "fz", "mx", "my", "mz", "kappa", "alpha", "kappa_t", "alpha_t",
                 "gamma_t", "phi_t", "sigma_kappa", "sigma_alpha", "vx", "vy", "omega", "re",
                 "flags", "mcx", "mcy", "mcz")
(O_FX, O_FY, O_FZ, O_MX, O_MY, O_MZ, O_KAPPA, O_ALPHA, O_KAPPA_T, O_ALPHA_T, O_GAMMA_T,
 O_PHI_T, O_SIGMA_KAPPA, O_SIGMA_ALPHA, O_VX, O_VY, O_OMEGA, O_RE, O_FLAGS, O_MCX, O_MCY,
 O_MCZ) = range(22)
N_OUTPUT = 22


@dataclass
class TireState:
    """Everything a Tire carries from one step to the next; copy it to save and restore."""

    u: float = 0.0
    v_alpha: float = 0.0
    v_gamma: float = 0.0
    v_phi: float = 0.0
    # inputs of the ODEs at the previous sample (first-order hold); None before the first
    a_prev: tuple[float, float, float, float] | None = None
    kappa_slide: float = math.inf    # sliding limits from the previous Magic Formula call
    alpha_slide: float = math.inf
    time: float = 0.0
    sigma_alpha: float | None = None   # sigma_alpha of the last step (eq. 25 rescaling)
    fx: float = 0.0                    # last forces (MF 6.x vertical model)
    fy: float = 0.0

    def to_row(self, row: np.ndarray) -> None:
        a = (0.0,) * 4 if self.a_prev is None else self.a_prev
        row[:] = (self.u, self.v_alpha, self.v_gamma, self.v_phi, *a,
                  0.0 if self.a_prev is None else 1.0, self.kappa_slide, self.alpha_slide,
                  self.time, NAN if self.sigma_alpha is None else self.sigma_alpha,
                  self.fx, self.fy)

    @classmethod
    def from_row(cls, r: np.ndarray) -> "TireState":
        r = [float(x) for x in r]
        return cls(r[S_U], r[S_V_ALPHA], r[S_V_GAMMA], r[S_V_PHI],
                   tuple(r[S_A0:S_A3 + 1]) if r[S_HAS_PREV] else None, r[S_KAPPA_SLIDE],
                   r[S_ALPHA_SLIDE], r[S_TIME],
                   None if isnan(r[S_SIGMA_ALPHA]) else r[S_SIGMA_ALPHA], r[S_FX], r[S_FY])


class StateView:
    """Named read and write access to a Tire's state row (the scalar TireState fields)."""

    SLOTS = {"u": S_U, "v_alpha": S_V_ALPHA, "v_gamma": S_V_GAMMA, "v_phi": S_V_PHI,
             "kappa_slide": S_KAPPA_SLIDE, "alpha_slide": S_ALPHA_SLIDE, "time": S_TIME,
             "sigma_alpha": S_SIGMA_ALPHA, "fx": S_FX, "fy": S_FY}

    def __init__(self, tire):
        object.__setattr__(self, "_tire", tire)

    def __getattr__(self, name):
        if name not in self.SLOTS:
            return getattr(TireState.from_row(self._tire.state_row), name)
        return float(self._tire.state_row[self.SLOTS[name]])

    def __setattr__(self, name, value):
        if name not in self.SLOTS:
            raise AttributeError(f"state has no settable field {name!r}")
        self._tire.state_row[self.SLOTS[name]] = value


def initial_state(row: np.ndarray) -> None:
    """Undeflected tyre, no input history, into a state row."""
    TireState().to_row(row)


class TireOutput(NamedTuple):
    """Result of one step. Contact-frame (ISO-W) forces and moments of the road on the tyre.

    A named tuple (read-only), built straight from the compiled step's result tuple."""

    fx: float
    fy: float
    fz: float
    mx: float
    my: float
    mz: float
    kappa: float          # kinematic slips (report eq. 1-2) [-], [rad]
    alpha: float
    kappa_t: float        # transient slips fed to the Magic Formula (eq. 19-24)
    alpha_t: float
    gamma_t: float
    phi_t: float          # transient spin slip [1/m] (not used by MF 5.2)
    sigma_kappa: float    # relaxation lengths [m]
    sigma_alpha: float
    vx: float             # contact-point speeds [m/s] and spin [rad/s]
    vy: float
    omega: float
    re: float             # effective rolling radius [m]
    flags: int            # TIRE_FLAGS bits
    moment_centre: tuple[float, float, float]   # moment about the wheel centre, contact axes
    rotation: tuple       # world-from-contact rotation, rows (columns are x_c, y_c, z_c)

    @property
    def force(self) -> tuple[float, float, float]:
        return (self.fx, self.fy, self.fz)

    @property
    def moment(self) -> tuple[float, float, float]:
        return (self.mx, self.my, self.mz)

    def as_dict(self) -> dict:
        """The fields fx .. flags (not moment_centre and rotation) by name."""
        return dict(zip(self._fields[:O_FLAGS + 1], self))

    @classmethod
    def from_row(cls, o, rotation) -> "TireOutput":
        v = o.tolist()
        return _new_output(cls, (*v[:O_FLAGS], int(v[O_FLAGS]), (v[O_MCX], v[O_MCY], v[O_MCZ]),
                                 rotation))


_new_output = tuple.__new__     # a TireOutput from a tuple of its fields, without re-packing


@kernel
def _phi(z):
    """(exp(-z), phi1, phi2) with phi1 = (1 - e^-z) / z, phi2 = (z - 1 + e^-z) / z^2."""
    if z < 1e-4:   # series: the closed forms lose all digits as z -> 0
        return exp(-z), 1.0 - z / 2.0 + z * z / 6.0, 0.5 - z / 6.0 + z * z / 24.0
    m = expm1(-z)
    return exp(-z), -m / z, (z + m) / (z * z)


@kernel
def exact_step(x0, a0, a1, b, h):
    """x(h) for dx/dt = a(t) - b x, a linear from a0 to a1 over [0, h], b >= 0 constant."""
    return _exact_step_phi(x0, a0, a1, h, _phi(b * h))


@kernel(inline="always")
def _exact_step_phi(x0, a0, a1, h, phi):
    """:func:`exact_step` with ``phi`` = _phi(b h) given (shared by the states of one b)."""
    e, p1, p2 = phi
    return e * x0 + h * (a0 * p1 + (a1 - a0) * p2)


@kernel
def _damped(slip, damping):
    """slip + damping, except that damping may bring a non-zero slip to zero but never
    past it (report eq. 24 with the no-reversal rule of this module)."""
    out = slip + damping
    if slip * out < 0.0:
        return 0.0
    return out


@kernel
def _eps_gamma(c, fz):
    """Camber reduction factor of the spin slip ([P] 4.90); 0 without turn slip."""
    if not c[TURN_SLIP]:
        return 0.0
    return c[PECP1] * (1.0 + c[PECP2] * (fz - c[FZ0P]) / c[FZ0P])


@kernel
def vertical_load(c, g, st, inp):
    """(Fz [N], airborne = no load): prescribed, or from the penetration: MF 6.1 / 6.2 vertical
    model (tire_model.vertical, with the previous step's Fx, Fy) or, for MF 5.2, the
    linear VERTICAL_STIFFNESS; plus VERTICAL_DAMPING times the penetration rate."""
    if not isnan(inp[I_FZ]):
        return max(inp[I_FZ], 0.0), inp[I_FZ] <= 0.0
    pen = inp[I_PENETRATION]
    if pen <= 0.0:
        return 0.0, True
    if c[MF62]:
        reach = c[UNLOADED_RADIUS] - pen
        spring = _vertical_force_62(c, reach, inp[I_GAMMA], inp[I_OMEGA], st[S_FX], st[S_FY],
                                    g[G_DPI])[0]
    elif c[MF6]:
        rho = pen + _free_radius(c, inp[I_OMEGA]) - c[UNLOADED_RADIUS]
        spring = _vertical_force_61(c, rho, inp[I_OMEGA], st[S_FX], st[S_FY], g[G_DPI])
    else:
        spring = c[VERTICAL_STIFFNESS] * pen
    fz = max(spring + c[VERTICAL_DAMPING] * inp[I_PENETRATION_RATE], 0.0)
    # no load is no contact (rebound faster than the spring, or an MF 6.1 tyre inside its
    # free radius), as a prescribed Fz <= 0 (README flags: airborne)
    return fz, fz <= 0.0


@kernel
def _nonlinear_sigma_alpha(cp, g, fz, alpha_t, gamma, vx, sigma0):
    """Report eq. 25: sigma_alpha = dFy/dtan(alpha') / C_Fy, i.e. sigma0 scaled by the
    local slope of the pure-slip Fy (coefficients ``cp``, USE_MODE 3) over the cornering
    stiffness (floor 5 %)."""
    h = 1e-5
    fy1 = fy0 = kya0 = 0.0
    for j in range(2):   # one call site of the Magic Formula: it is compiled in once
        a = alpha_t + h if j == 0 else alpha_t - h
        r = mf.mf_evaluate(cp, fz, 0.0, a, gamma, vx, NAN, 1.0, 0.0, g[G_PRESSURE], NAN, NAN,
                           NAN)
        if j == 0:
            fy1 = r[1]
        else:
            fy0, kya0 = r[1], r[10]
    slope = (fy1 - fy0) / (math.tan(alpha_t + h) - math.tan(alpha_t - h))
    return sigma0 * max(0.05, min(1.0, abs(slope / kya0))) if kya0 else sigma0


@kernel
def step_wheel(c, cp, g, st, inp, dt, out):
    """Advance one wheel's state row ``st`` by ``dt`` [s] to the input row ``inp``; the
    forces and slips go to the output row ``out``. ``c``: its coefficients, ``cp`` the
    same tyre in USE_MODE 3 (eq. 25), ``g`` its settings row."""
    vx, vy, omega, gamma_c = inp[I_VX], inp[I_VY], inp[I_OMEGA], inp[I_GAMMA]
    dpi, pressure = g[G_DPI], g[G_PRESSURE]
    fz, airborne = vertical_load(c, g, st, inp)
    re = mf.rolling_radius(c, fz, omega, dpi)
    vsx = vx - omega * re                                  # report eq. 6-7
    ax = abs(vx)
    kappa, alpha = kinematic_slips(vx, vy, vsx)
    sk, sa_g = relaxation.sigmas(c, fz, gamma_c, g[G_FORM], g[G_C_FX], g[G_C_FY], dpi)
    sa = sa_g
    flags = AIRBORNE if airborne else 0

    if g[G_STEADY]:
        pt = 0.0
        if c[TURN_SLIP]:   # kinematic spin slip, report eq. 17 ([P] 4.76)
            vcp = max(math.hypot(vx, vy), c[VXLOW])
            pt = spin_slip_rate_term(vx, omega, gamma_c, inp[I_YAW_RATE],
                                     _eps_gamma(c, fz)) / vcp
        kt, at, gt = kappa, alpha, gamma_c
        st[S_TIME] += dt
    else:
        a1_0, a1_1, a1_2 = -vsx, vy, ax * gamma_c
        a1_3 = spin_slip_rate_term(vx, omega, gamma_c, inp[I_YAW_RATE], _eps_gamma(c, fz))
        if st[S_HAS_PREV] and not g[G_ZOH]:     # first-order hold, or the newest held
            a0_0, a0_1, a0_2, a0_3 = st[S_A0], st[S_A1], st[S_A2], st[S_A3]
        else:
            a0_0, a0_1, a0_2, a0_3 = a1_0, a1_1, a1_2, a1_3
        if g[G_NONLINEAR] and st[S_SIGMA_ALPHA] > 0.0 and not airborne:   # 0: was airborne
            # eq. 25: sigma_alpha follows the slope of Fy at the current alpha'; the
            # deflection is rescaled so that tan(alpha') = v_alpha / sigma stays put
            prev = atan(st[S_V_ALPHA] / st[S_SIGMA_ALPHA])
            sa = _nonlinear_sigma_alpha(cp, g, fz, prev, gamma_c, vx, sa_g)
            st[S_V_ALPHA] *= sa / st[S_SIGMA_ALPHA]
        st[S_SIGMA_ALPHA] = sa
        if airborne:   # no contact: the carcass springs back at once
            st[S_U] = st[S_V_ALPHA] = st[S_V_GAMMA] = st[S_V_PHI] = 0.0
        else:
            bk, ba, bg = ax / sk, ax / sa, ax / sa_g
            # one _phi (an exp and an expm1) per distinct b: v_gamma and v_phi share
            # sigma_alpha of eq. 27 / 29, and so does v_alpha unless eq. 25 rescaled it
            phi_g = _phi(bg * dt)
            phi_a = phi_g if ba == bg else _phi(ba * dt)
            st[S_U] = exact_step(st[S_U], a0_0, a1_0, bk, dt)
            st[S_V_ALPHA] = _exact_step_phi(st[S_V_ALPHA], a0_1, a1_1, dt, phi_a)
            st[S_V_GAMMA] = _exact_step_phi(st[S_V_GAMMA], a0_2, a1_2, dt, phi_g)
            st[S_V_PHI] = _exact_step_phi(st[S_V_PHI], a0_3, a1_3, dt, phi_g)
        st[S_A0], st[S_A1], st[S_A2], st[S_A3] = a1_0, a1_1, a1_2, a1_3
        st[S_HAS_PREV] = 1.0
        st[S_TIME] += dt
        r = ax / c[VXLOW]
        if r < 1.0:   # sliding limit on the deflections (module docstring)
            widen = 1.0 / (1.0 - r)
            u_max = sk * st[S_KAPPA_SLIDE] * widen
            v_max = sa * st[S_ALPHA_SLIDE] * widen
            if abs(st[S_U]) > u_max or abs(st[S_V_ALPHA]) > v_max:
                flags |= SLIDING_LIMIT
                st[S_U] = max(-u_max, min(u_max, st[S_U]))
                st[S_V_ALPHA] = max(-v_max, min(v_max, st[S_V_ALPHA]))
        kt = st[S_U] / sk                                    # eq. 19
        tan_at = st[S_V_ALPHA] / sa                          # eq. 20
        gt = st[S_V_GAMMA] / sa_g                            # eq. 21
        pt = st[S_V_PHI] / sa_g                              # eq. 22
        if airborne:     # no contact, no slip (a length is 0 at Fz = 0 when FZMIN = 0)
            kt = tan_at = gt = pt = 0.0
        if r < 1.0 and not airborne:                         # eq. 23-24
            d_low = 0.5 * g[G_K_VLOW] * (1.0 + cos(math.pi * r))
            kxk = mf.kxk(c, fz, (fz - c[FZ0P]) / c[FZ0P], dpi)
            kya = abs(mf.kya(c, fz, gamma_c * c[LGAY], dpi))
            kt = _damped(kt, -d_low * vsx / kxk if kxk > 0 else 0.0)
            tan_at = _damped(tan_at, d_low * vy / kya if kya > 0 else 0.0)
            flags |= LOW_SPEED_DAMPING
        at = atan(tan_at)
    # one call site of the Magic Formula (it is compiled into this function once); the
    # steady model fades the kinematic slips below VXLOW, the transient one does not
    # besides the spin phi the turn slip phi_t = -psi_dot / V_c ([P] 4.75) enters M_zphi90
    # ([P] 4.E104); the steady model gives it. No state of the report relaxes it, and the
    # kinematic one beside the relaxed spin phi' made Mz jump the wrong way after a yaw-rate
    # step, so the transient model leaves it out (M_zphi90 = 0, README "Model")
    ptt = (-inp[I_YAW_RATE] / max(math.hypot(vx, vy), c[VXLOW])
           if c[TURN_SLIP] and g[G_STEADY] else NAN)
    res = mf.mf_evaluate(c, fz, kt, at, gt, vx, omega, 1.0, g[G_STEADY], pressure, ptt,
                         pt if c[TURN_SLIP] else NAN, re)
    if not g[G_STEADY]:
        if res[9] > 0.0 and fz > 0.0:                        # K_xk, mu_x Fz / K_xk
            st[S_KAPPA_SLIDE] = res[11] * res[5] / res[9]
        if res[10] != 0.0 and fz > 0.0:                      # K_ya, mu_y Fz / |K_ya|
            st[S_ALPHA_SLIDE] = res[12] * res[5] / abs(res[10])

    flags |= int(res[16])
    fx, fy, mx, my, mz = res[0], res[1], res[2], res[3], res[4]
    st[S_FX], st[S_FY] = fx, fy
    if isnan(inp[I_RPC_X]):
        rx, ry, rz = 0.0, 0.0, -(c[UNLOADED_RADIUS] - fz / c[VERTICAL_STIFFNESS])
    else:
        rx, ry, rz = inp[I_RPC_X], inp[I_RPC_Y], inp[I_RPC_Z]
    # moment about the wheel centre: M_C + r_(centre->C) x F   (contact axes)
    out[O_FX], out[O_FY], out[O_FZ], out[O_MX], out[O_MY], out[O_MZ] = fx, fy, fz, mx, my, mz
    out[O_KAPPA], out[O_ALPHA], out[O_KAPPA_T], out[O_ALPHA_T] = kappa, alpha, kt, at
    out[O_GAMMA_T], out[O_PHI_T], out[O_SIGMA_KAPPA], out[O_SIGMA_ALPHA] = gt, pt, sk, sa
    out[O_VX], out[O_VY], out[O_OMEGA], out[O_RE], out[O_FLAGS] = vx, vy, omega, res[15], flags
    out[O_MCX] = mx + ry * fz - rz * fy
    out[O_MCY] = my + rz * fx - rx * fz
    out[O_MCZ] = mz + rx * fy - ry * fx


@kernel
def step_one(params, st, io, dt, vx, vy, omega, gamma, yaw_rate, fz, penetration,
             penetration_rate, rpc_x, rpc_y, rpc_z):
    """:func:`step_wheel` for :meth:`Tire.step`, with few array arguments (each costs the
    call from Python about 0.15 us): ``params`` = the coefficients, the USE_MODE 3
    coefficients and the settings row end to end; ``io`` = the input row, then the output
    row; the inputs as floats (slots I_*). Returns the fields of :class:`TireOutput` but
    the rotation (one tuple: cheaper to box than the row is to convert)."""
    n = (params.size - N_SETTINGS) // 2
    inp = io[:N_INPUT]
    inp[I_VX], inp[I_VY], inp[I_OMEGA], inp[I_GAMMA], inp[I_YAW_RATE] = (
        vx, vy, omega, gamma, yaw_rate)
    inp[I_FZ], inp[I_PENETRATION], inp[I_PENETRATION_RATE] = fz, penetration, penetration_rate
    inp[I_RPC_X], inp[I_RPC_Y], inp[I_RPC_Z] = rpc_x, rpc_y, rpc_z
    o = io[N_INPUT:]
    step_wheel(params[:n], params[n:2 * n], params[2 * n:], st, inp, dt, o)
    return (o[O_FX], o[O_FY], o[O_FZ], o[O_MX], o[O_MY], o[O_MZ], o[O_KAPPA], o[O_ALPHA],
            o[O_KAPPA_T], o[O_ALPHA_T], o[O_GAMMA_T], o[O_PHI_T], o[O_SIGMA_KAPPA],
            o[O_SIGMA_ALPHA], o[O_VX], o[O_VY], o[O_OMEGA], o[O_RE], int(o[O_FLAGS]),
            (o[O_MCX], o[O_MCY], o[O_MCZ]))


def input_row(cs: ContactState, row: np.ndarray) -> None:
    """A ContactState into an input row."""
    r = cs.centre_to_contact
    row[:] = (cs.vx, cs.vy, cs.omega, cs.gamma, cs.yaw_rate, NAN if cs.fz is None else cs.fz,
              cs.penetration, cs.penetration_rate, *((NAN,) * 3 if r is None else r))


class Tire:
    """One tyre: step it by ``dt`` with a :class:`ContactState`; it returns a TireOutput.

    ``model``: 'transient' (default) or 'steady' (kinematic slips straight into the Magic
    Formula, with the MF-Tyre low-speed slip reduction). ``relaxation_form``: 'pac2002'
    (report eq. 26-27), 'pacejka' (eq. 28-29 with carcass stiffnesses ``c_fx``, ``c_fy``
    [N/m], or an MF 6.x file's), or 'auto' (pac2002 if the file has PTX/PTY, else pacejka).
    ``pressure``: inflation pressure [Pa] for MF 6.x files (default the file's INFLPRES).
    ``nonlinear``: report eq. 25, sigma_alpha scaled by the slope of Fy at alpha'
    over the cornering stiffness (for inputs up to 15 Hz). ``side``: 'left' / 'right', the
    side the wheel is mounted on (None: as the file says). ``friction_scale`` multiplies
    LMUX and LMUY. ``low_speed_damping``: D_low of eq. 23 at standstill [N s/m] (default
    the report's 2 x 385). ``input_hold``: the ODE inputs between two samples, linear
    ('first_order', default) or the newest held ('zero_order'). Vertical load: the
    ContactState's ``fz`` when given, otherwise from the penetration with the file's
    vertical stiffness and damping.

    Its state, settings and coefficients are rows of float arrays (``state_row``,
    ``settings``, ``coeffs.array``): :class:`tire_model.batch.TireBatch` steps many tyres
    at once with the same compiled :func:`step_wheel`.
    """

    def __init__(self, params: TireParameters, *, model: str = "transient",
                 relaxation_form: str = "auto", c_fx: float | None = None,
                 c_fy: float | None = None, nonlinear: bool = False, side: str | None = None,
                 friction_scale: float = 1.0, use_mode: int | None = None,
                 pressure: float | None = None, low_speed_damping: float = K_VLOW,
                 input_hold: str = "first_order"):
        if model not in ("transient", "steady"):
            raise ValueError(f"model {model!r}: 'transient' or 'steady'")
        if not (friction_scale > 0.0 and math.isfinite(friction_scale)):
            raise ValueError(f"friction_scale must be positive, is {friction_scale}")
        if not (math.isfinite(low_speed_damping) and low_speed_damping >= 0.0):
            raise ValueError(f"low_speed_damping must be >= 0 [N s/m], is {low_speed_damping}")
        if input_hold not in ("first_order", "zero_order"):
            raise ValueError(f"input_hold {input_hold!r}: 'first_order' or 'zero_order'")
        if friction_scale != 1.0:
            params = params.with_values(LMUX=params.LMUX * friction_scale,
                                        LMUY=params.LMUY * friction_scale)
        self.params = params
        self.side_sign = frames.tire_side_sign(params, side, use_mode)
        self.coeffs = mf.Coefficients(params, side=self.side_sign, use_mode=use_mode)
        # the same tyre with uncombined slip, for the slope of eq. 25
        self.pure_coeffs = mf.Coefficients(params, side=self.side_sign, use_mode=3)
        self.model = model
        self.nonlinear = nonlinear
        c = self.coeffs
        if pressure is not None and not (math.isfinite(pressure) and pressure > 0.0):
            raise ValueError(f"inflation pressure must be positive [Pa], is {pressure}")
        # inflation pressure [Pa] (MF 6.x; MF 5.2 has no pressure terms) and its increment
        self.pressure = (params.INFLPRES if pressure is None else
                         min(max(pressure, params.PRESMIN), params.PRESMAX))
        self.dpi = (self.pressure - c.NOMPRES) / c.NOMPRES if c.MF6 else 0.0
        self.relaxation_form = relaxation_form
        self.c_fx, self.c_fy = c_fx, c_fy
        # validate the relaxation settings now, not at the first step
        form, cfx, cfy = relaxation.form_code(c, relaxation_form, c_fx, c_fy)
        self.settings = np.array([float(model == "steady"), float(nonlinear), form, cfx, cfy,
                                  self.pressure, self.dpi, float(low_speed_damping),
                                  float(input_hold == "zero_order")])
        self.settings.flags.writeable = False
        self.state_row = np.empty(N_STATE)
        self.reset()
        # step_one's arguments: coefficients | USE_MODE 3 coefficients | settings; input |
        # output
        self._params = np.concatenate([self.coeffs.array, self.pure_coeffs.array,
                                       self.settings])
        self._params.flags.writeable = False
        # (rows are sliced from _io where used, not kept as views: a copied Tire keeps working)
        self._io = np.empty(N_INPUT + N_OUTPUT)

    # --- state -------------------------------------------------------------------------
    def reset(self) -> None:
        """Undeflected tyre, no input history."""
        initial_state(self.state_row)

    @property
    def state(self) -> "StateView":
        """The live state: ``tire.state.u = x`` writes the row (copies: :meth:`get_state`)."""
        return StateView(self)

    def get_state(self) -> TireState:
        return TireState.from_row(self.state_row)

    def set_state(self, state: TireState) -> None:
        state.to_row(self.state_row)

    # --- one step ------------------------------------------------------------------------
    def vertical_load(self, cs: ContactState) -> tuple[float, bool]:
        """(Fz [N], airborne) for ``cs`` in the current state (see :func:`vertical_load`)."""
        inp = self._io[:N_INPUT]
        input_row(cs, inp)
        fz, airborne = vertical_load(self.coeffs.array, self.settings, self.state_row,
                                     inp)
        return float(fz), bool(airborne)

    def sigmas(self, fz: float, gamma: float) -> tuple[float, float]:
        g = self.settings
        return relaxation.sigmas(self.coeffs.array, float(fz), float(gamma), g[G_FORM],
                                 g[G_C_FX], g[G_C_FY], self.dpi)

    def step(self, dt: float, cs: ContactState) -> TireOutput:
        """Advance the states by ``dt`` [s] to the inputs ``cs`` and evaluate the forces."""
        if not dt >= 0.0:
            raise ValueError(f"dt must be >= 0, is {dt}")
        r, fz = cs.centre_to_contact, cs.fz
        if r is None:
            r = _STRAIGHT_DOWN
        # step_one's entry point converts the numbers as float() would
        res = (_step or _step_entry())(
            self._params, self.state_row, self._io, dt, cs.vx, cs.vy, cs.omega, cs.gamma,
            cs.yaw_rate, NAN if fz is None else fz, cs.penetration, cs.penetration_rate,
            r[0], r[1], r[2])
        return _new_output(TireOutput, res + (cs.rotation,))


_STRAIGHT_DOWN = (NAN, NAN, NAN)    # no centre-to-contact vector: from the unloaded radius
_step = None     # step_one's entry point for Tire.step (jit.entry), made at its first call


def _step_entry():
    global _step
    ro = np.zeros(1)
    ro.flags.writeable = False          # as Tire._params
    _step = jit.entry(step_one, ro, np.zeros(1), np.zeros(1), *(0.0,) * 12)
    return _step
