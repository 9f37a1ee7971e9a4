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
step and the input a(t) linear between the previous and the current sample; its exact
solution (the exponential integrator below) is exact for constant slip, unconditionally
stable for any step and any speed, and needs no division by V_x: standstill and
reversing are ordinary inputs.

Low speed (|V_x| < VXLOW):

- damping, report eq. 23-24: D_low = k_vlow (1 + cos(pi |V_x| / VXLOW)) / 2 with
  k_vlow = 770 N s/m (the report's 385 (1 + cos)); it adds D_low V_y / |C_Fa| to tan(alpha')
  and - D_low V_sx / C_Fk to kappa'. It may reduce a transient slip to zero but never
  reverses its sign: it damps the carcass, it does not push it the other way;
- sliding limit: at standstill nothing relaxes the deflection (b = 0), so it integrates
  the slip velocity like a spring. The contact slides once the spring force reaches the
  friction limit, so |kappa'| <= mu_x Fz / K_xk and |tan alpha'| <= mu_y Fz / |K_ya|,
  a limit that widens as 1 / (1 - |V_x| / VXLOW) and is gone at VXLOW. Noise on the
  inputs at standstill therefore never integrates into growing forces.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

from . import frames, magic_formula as mf, relaxation, vertical
from .kinematics import ContactState, kinematic_slips, spin_slip_rate_term
from .tire_properties import TireParameters

K_VLOW = 770.0          # N s/m, low-speed damping at standstill (report eq. 23: 2 x 385)

# Flags of TireOutput beyond the Magic Formula's FLAGS bits.
AIRBORNE, LOW_SPEED_DAMPING, SLIDING_LIMIT = 64, 128, 256
TIRE_FLAGS = {**mf.FLAGS, "airborne": AIRBORNE, "low_speed_damping": LOW_SPEED_DAMPING,
              "sliding_limit": SLIDING_LIMIT}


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


@dataclass
class TireOutput:
    """Result of one step. Contact-frame (ISO-W) forces and moments of the road on the tyre."""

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
        return {f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in ("rotation", "moment_centre")}


def _phi(z: float) -> tuple[float, float, float]:
    """(exp(-z), phi1, phi2) with phi1 = (1 - e^-z) / z, phi2 = (z - 1 + e^-z) / z^2."""
    if z < 1e-4:   # series: the closed forms lose all digits as z -> 0
        return math.exp(-z), 1.0 - z / 2.0 + z * z / 6.0, 0.5 - z / 6.0 + z * z / 24.0
    e = math.exp(-z)
    return e, -math.expm1(-z) / z, (z + math.expm1(-z)) / (z * z)


def exact_step(x0: float, a0: float, a1: float, b: float, h: float) -> float:
    """x(h) for dx/dt = a(t) - b x, a linear from a0 to a1 over [0, h], b >= 0 constant."""
    e, p1, p2 = _phi(b * h)
    return e * x0 + h * (a0 * p1 + (a1 - a0) * p2)


class Tire:
    """One tyre: step it by ``dt`` with a :class:`ContactState`; it returns a TireOutput.

    ``model``: 'transient' (default) or 'steady' (kinematic slips straight into the Magic
    Formula, with the MF-Tyre low-speed slip reduction). ``relaxation_form``: 'pac2002'
    (report eq. 26-27), 'pacejka' (eq. 28-29 with carcass stiffnesses ``c_fx``, ``c_fy``
    [N/m], or an MF 6.x file's), or 'auto' (pac2002 if the file has PTX/PTY, else pacejka).
    ``pressure``: inflation pressure [Pa] for MF 6.x files (default the file's INFLPRES). ``nonlinear``: report eq. 25, sigma_alpha scaled by the slope of Fy at alpha'
    over the cornering stiffness (for inputs up to 15 Hz). ``side``: 'left' / 'right', the
    side the wheel is mounted on (None: as the file says). ``friction_scale`` multiplies
    LMUX and LMUY. Vertical load: the ContactState's ``fz`` when given, otherwise from the
    penetration with the file's vertical stiffness and damping.
    """

    def __init__(self, params: TireParameters, *, model: str = "transient",
                 relaxation_form: str = "auto", c_fx: float | None = None,
                 c_fy: float | None = None, nonlinear: bool = False, side: str | None = None,
                 friction_scale: float = 1.0, use_mode: int | None = None,
                 pressure: float | None = None):
        if model not in ("transient", "steady"):
            raise ValueError(f"model {model!r}: 'transient' or 'steady'")
        if not (friction_scale > 0.0 and math.isfinite(friction_scale)):
            raise ValueError(f"friction_scale must be positive, is {friction_scale}")
        if friction_scale != 1.0:
            params = params.with_values(LMUX=params.LMUX * friction_scale,
                                        LMUY=params.LMUY * friction_scale)
        self.params = params
        self.side_sign = frames.tire_side_sign(params, side, use_mode)
        self.coeffs = mf.Coefficients(params, side=self.side_sign, use_mode=use_mode)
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
        relaxation.relaxation_lengths(self.coeffs, params.FNOMIN, 0.0, relaxation_form,
                                      c_fx, c_fy, self.dpi)
        self.state = TireState()

    # --- state -------------------------------------------------------------------------
    def reset(self) -> None:
        """Undeflected tyre, no input history."""
        self.state = TireState()

    def get_state(self) -> TireState:
        return dataclasses.replace(self.state)

    def set_state(self, state: TireState) -> None:
        self.state = dataclasses.replace(state)

    # --- one step ------------------------------------------------------------------------
    def vertical_load(self, cs: ContactState) -> tuple[float, bool]:
        """(Fz [N], airborne): prescribed, or from the penetration: MF 6.1 / 6.2 vertical
        model (tire_model.vertical, with the previous step's Fx, Fy) or, for MF 5.2, the
        linear VERTICAL_STIFFNESS; plus VERTICAL_DAMPING times the penetration rate."""
        if cs.fz is not None:
            return max(float(cs.fz), 0.0), cs.fz <= 0.0
        if cs.penetration <= 0.0:
            return 0.0, True
        p, c, st = self.params, self.coeffs, self.state
        if p.format == "MF6.2":
            reach = p.UNLOADED_RADIUS - cs.penetration
            spring = vertical.vertical_force_62(c, reach, cs.gamma, cs.omega, st.fx, st.fy,
                                                self.dpi)[0]
        elif c.MF6:
            rho = cs.penetration + vertical.free_radius(c, cs.omega) - p.UNLOADED_RADIUS
            spring = vertical.vertical_force_61(c, rho, cs.omega, st.fx, st.fy, self.dpi)
        else:
            spring = p.VERTICAL_STIFFNESS * cs.penetration
        fz = spring + p.VERTICAL_DAMPING * cs.penetration_rate
        return max(fz, 0.0), False

    def sigmas(self, fz: float, gamma: float) -> tuple[float, float]:
        return relaxation.relaxation_lengths(self.coeffs, fz, gamma, self.relaxation_form,
                                             self.c_fx, self.c_fy, self.dpi)

    def step(self, dt: float, cs: ContactState) -> TireOutput:
        """Advance the states by ``dt`` [s] to the inputs ``cs`` and evaluate the forces."""
        if not dt >= 0.0:
            raise ValueError(f"dt must be >= 0, is {dt}")
        c = self.coeffs
        st = self.state
        fz, airborne = self.vertical_load(cs)
        re = mf.effective_rolling_radius(c, fz, cs.omega, self.dpi)
        vsx = cs.slip_velocity_x(re)
        vx, ax = cs.vx, abs(cs.vx)
        kappa, alpha = kinematic_slips(vx, cs.vy, vsx)
        gamma_c = cs.gamma            # camber and spin are mirrored inside the MF
        sk, sa_g = self.sigmas(fz, gamma_c)
        sa = sa_g
        flags = AIRBORNE if airborne else 0

        if self.model == "steady":
            pt = 0.0
            if c.TURN_SLIP:   # kinematic spin slip, report eq. 17 ([P] 4.76)
                vcp = max(math.hypot(vx, cs.vy), c.VXLOW)
                pt = spin_slip_rate_term(vcp, cs.omega, gamma_c, cs.yaw_rate,
                                         self._eps_gamma(fz)) / vcp
            res = mf.evaluate(c, fz, kappa, alpha, gamma_c, vx, cs.omega,
                              pressure=self.pressure, phi=pt if c.TURN_SLIP else None)
            kt, at, gt = kappa, alpha, gamma_c
            st.time += dt
        else:
            a1 = (-vsx, cs.vy, ax * gamma_c,
                  spin_slip_rate_term(vx, cs.omega, gamma_c, cs.yaw_rate, self._eps_gamma(fz)))
            a0 = a1 if st.a_prev is None else st.a_prev
            if self.nonlinear and st.sigma_alpha is not None and not airborne:
                # eq. 25: sigma_alpha follows the slope of Fy at the current alpha'; the
                # deflection is rescaled so that tan(alpha') = v_alpha / sigma stays put
                prev = math.atan(st.v_alpha / st.sigma_alpha)
                sa = self._nonlinear_sigma_alpha(fz, prev, gamma_c, vx, sa_g)
                st.v_alpha *= sa / st.sigma_alpha
            st.sigma_alpha = sa
            if airborne:   # no contact: the carcass springs back at once
                st.u = st.v_alpha = st.v_gamma = st.v_phi = 0.0
            else:
                bk, ba, bg = ax / sk, ax / sa, ax / sa_g
                st.u = exact_step(st.u, a0[0], a1[0], bk, dt)
                st.v_alpha = exact_step(st.v_alpha, a0[1], a1[1], ba, dt)
                st.v_gamma = exact_step(st.v_gamma, a0[2], a1[2], bg, dt)
                st.v_phi = exact_step(st.v_phi, a0[3], a1[3], bg, dt)
            st.a_prev = a1
            st.time += dt
            r = ax / c.VXLOW
            if r < 1.0:   # sliding limit on the deflections (module docstring)
                widen = 1.0 / (1.0 - r)
                u_max = sk * st.kappa_slide * widen
                v_max = sa * st.alpha_slide * widen
                if abs(st.u) > u_max or abs(st.v_alpha) > v_max:
                    flags |= SLIDING_LIMIT
                    st.u = max(-u_max, min(u_max, st.u))
                    st.v_alpha = max(-v_max, min(v_max, st.v_alpha))
            kt = st.u / sk                                       # eq. 19
            tan_at = st.v_alpha / sa                             # eq. 20
            gt = st.v_gamma / sa_g                               # eq. 21
            pt = st.v_phi / sa_g                                 # eq. 22
            if r < 1.0 and not airborne:                         # eq. 23-24
                d_low = 0.5 * K_VLOW * (1.0 + math.cos(math.pi * r))
                kxk = mf.slip_stiffness_x(c, fz, (fz - c.FZ0P) / c.FZ0P, self.dpi)
                kya = abs(mf.cornering_stiffness(c, fz, gamma_c * c.LGAY, self.dpi))
                kt = _damped(kt, -d_low * vsx / kxk if kxk > 0 else 0.0)
                tan_at = _damped(tan_at, d_low * cs.vy / kya if kya > 0 else 0.0)
                flags |= LOW_SPEED_DAMPING
            at = math.atan(tan_at)
            res = mf.evaluate(c, fz, kt, at, gt, vx, cs.omega, reduce_slips=False,
                              pressure=self.pressure, phi=pt if c.TURN_SLIP else None)
            if res.kxk > 0.0 and fz > 0.0:
                st.kappa_slide = res.mux * res.fz / res.kxk
            if res.kya != 0.0 and fz > 0.0:
                st.alpha_slide = res.muy * res.fz / abs(res.kya)

        flags |= res.flags
        fx, fy, mx, my, mz = res.fx, res.fy, res.mx, res.my, res.mz
        st.fx, st.fy = fx, fy
        r_pc = cs.centre_to_contact
        if r_pc is None:
            r_pc = (0.0, 0.0, -(self.params.UNLOADED_RADIUS - fz / self.params.VERTICAL_STIFFNESS))
        # moment about the wheel centre: M_C + r_(centre->C) x F   (contact axes)
        mcx = mx + r_pc[1] * fz - r_pc[2] * fy
        mcy = my + r_pc[2] * fx - r_pc[0] * fz
        mcz = mz + r_pc[0] * fy - r_pc[1] * fx
        return TireOutput(fx, fy, fz, mx, my, mz, kappa, alpha, kt, at, gt, pt, sk, sa, vx,
                          cs.vy, cs.omega, res.re, flags, (mcx, mcy, mcz), cs.rotation)

    def _eps_gamma(self, fz: float) -> float:
        """Camber reduction factor of the spin slip ([P] 4.90); 0 without turn slip."""
        c = self.coeffs
        if not c.TURN_SLIP:
            return 0.0
        return c.PECP1 * (1.0 + c.PECP2 * (fz - c.FZ0P) / c.FZ0P)

    def _nonlinear_sigma_alpha(self, fz, alpha_t, gamma, vx, sigma0):
        """Report eq. 25: sigma_alpha = dFy/dtan(alpha') / C_Fy, i.e. sigma0 scaled by the
        local slope of the pure-slip Fy over the cornering stiffness (floor 5 %)."""
        h = 1e-5
        c3 = self._pure
        f1 = mf.evaluate(c3, fz, 0.0, alpha_t + h, gamma, vx, reduce_slips=False,
                         pressure=self.pressure).fy
        f0 = mf.evaluate(c3, fz, 0.0, alpha_t - h, gamma, vx, reduce_slips=False,
                         pressure=self.pressure)
        slope = (f1 - f0.fy) / (math.tan(alpha_t + h) - math.tan(alpha_t - h))
        return sigma0 * max(0.05, min(1.0, abs(slope / f0.kya))) if f0.kya else sigma0

    @property
    def _pure(self) -> mf.Coefficients:
        if not hasattr(self, "_pure_coeffs"):
            self._pure_coeffs = mf.Coefficients(self.params, side=self.side_sign, use_mode=3)
        return self._pure_coeffs


def _damped(slip: float, damping: float) -> float:
    """slip + damping, except that damping may bring a non-zero slip to zero but never
    past it (report eq. 24 with the no-reversal rule of this module)."""
    out = slip + damping
    if slip * out < 0.0:
        return 0.0
    return out
