"""The relaxation ODEs (report eq. 11, 14) against their exact solutions for inputs that are
constant or linear in time.

dx/dt = a(t) - b x with a(t) = a0 + (a1 - a0) t / h has the exact solution
x(h) = e^(-z) x0 + h (a0 phi1(z) + (a1 - a0) phi2(z)), z = b h, where phi1 = (1 - e^-z) / z
and phi2 = (z - 1 + e^-z) / z^2 are summed here from their full Taylor series (z <= 2) or
taken in closed form (z > 2): an independent evaluation at every z, in particular the
decades around the module's switch between its truncated series and its closed form.

Through the Tire at +-16.6 m/s (above VXLOW: no damping, no sliding limit), with a lateral
speed ramp V_y(t) = q t (first-order hold: the ODE input is exactly linear) the lateral
deflection is v(t) = q (t / b - (1 - e^(-b t)) / b^2), b = |V_x| / sigma_alpha; with a ramp of
the slip velocity V_sx the longitudinal deflection is the same with -q and sigma_kappa;
with ``input_hold='zero_order'`` each step sees the newest sample held, whose exact
solution is v_(n+1) = e^(-b h) v_n + V_y(t_(n+1)) (1 - e^(-b h)) / b. A linear input is
integrated exactly, so the substep length does not matter.
"""
import math

import pytest

from tire_model.kinematics import ContactState
from tire_model.transient import Tire, exact_step

V = 16.6


def _phis(z):
    if z <= 2.0:
        p1 = p2 = 0.0
        term1, term2 = 1.0, 0.5            # (-z)^k / (k+1)!, (-z)^k / (k+2)!
        for k in range(60):
            p1 += term1
            p2 += term2
            term1 *= -z / (k + 2)
            term2 *= -z / (k + 3)
        return p1, p2
    e = math.exp(-z)
    return (1.0 - e) / z, (z - 1.0 + e) / (z * z)


@pytest.mark.parametrize("z", [0.0, 1e-7, 5e-5, 1e-4, 2e-4, 1e-3, 0.01, 0.05, 0.3, 1.0,
                               2.5, 20.0])
@pytest.mark.parametrize("x0,a0,a1", [(0.3, -1.0, 2.0), (0.0, 0.7, 0.7), (-0.2, 0.0, -3.0)])
def test_exact_step_is_the_solution_of_the_ode_with_a_linear_input(z, x0, a0, a1):
    h = 0.01
    b = z / h
    p1, p2 = _phis(z)
    exact = math.exp(-z) * x0 + h * (a0 * p1 + (a1 - a0) * p2)
    assert exact_step(x0, a0, a1, b, h) == pytest.approx(exact, rel=1e-13, abs=1e-18)


def _ramp(tire, n, h, q, lateral, vx=V):
    """Step from rest: V_y (or V_sx) = q t at t = k h; returns (t, output) after each step.
    For V_sx the spin is set from the rolling radius R_e at this load (the premise that R_e
    stays put is asserted)."""
    fz = 4000.0
    re = Tire(tire.params).step(0.0, ContactState(vx=vx, vy=0.0, omega=vx / 0.3, gamma=0.0,
                                                  yaw_rate=0.0, fz=fz)).re
    states = []
    for k in range(n + 1):
        t = k * h
        vy, vsx = (q * t, 0.0) if lateral else (0.0, q * t)
        cs = ContactState(vx=vx, vy=vy, omega=(vx - vsx) / re, gamma=0.0, yaw_rate=0.0, fz=fz)
        out = tire.step(0.0 if k == 0 else h, cs)
        assert out.re == pytest.approx(re, rel=1e-12)
        states.append((t, out))
    return states


@pytest.mark.parametrize("lateral", [True, False])
@pytest.mark.parametrize("h", [0.002, 0.01])
@pytest.mark.parametrize("vx", [V, -V])          # reversing: the time constant is sigma / |V_x|
def test_a_ramp_in_slip_velocity_gives_the_exact_deflection(default_params, lateral, h, vx):
    tire = Tire(default_params)
    q = 0.5 if lateral else 0.2               # m/s^2
    for t, out in _ramp(tire, 40, h, q, lateral, vx):
        sigma = out.sigma_alpha if lateral else out.sigma_kappa
        b = abs(vx) / sigma
        v = q * (t / b + math.expm1(-b * t) / (b * b))     # v(0) = 0, dv/dt = q t - b v
        if lateral:
            assert math.tan(out.alpha_t) == pytest.approx(v / sigma, rel=1e-9, abs=1e-15)
        else:
            assert out.kappa_t == pytest.approx(-v / sigma, rel=1e-9, abs=1e-15)
    assert abs(out.kappa_t if not lateral else out.alpha_t) > 1e-4


@pytest.mark.parametrize("h", [0.002, 0.01])
def test_zero_order_hold_is_the_exact_solution_for_the_held_sample(default_params, h):
    tire = Tire(default_params, input_hold="zero_order")
    q, v = 0.5, 0.0
    for k, (t, out) in enumerate(_ramp(tire, 40, h, q, True)):
        b = V / out.sigma_alpha
        if k:
            v = math.exp(-b * h) * v - q * t * math.expm1(-b * h) / b
        assert math.tan(out.alpha_t) == pytest.approx(v / out.sigma_alpha, rel=1e-9,
                                                      abs=1e-15)


def test_the_substep_length_does_not_change_a_ramp(default_params):
    coarse = _ramp(Tire(default_params), 10, 0.01, 0.5, True)
    fine = _ramp(Tire(default_params), 100, 0.001, 0.5, True)
    for k, (t, out) in enumerate(coarse):
        assert fine[10 * k][0] == pytest.approx(t, abs=1e-15)
        assert out.alpha_t == pytest.approx(fine[10 * k][1].alpha_t, rel=1e-10, abs=1e-16)


@pytest.mark.parametrize("vx", [V, -V])
def test_a_yaw_rate_ramp_gives_the_exact_spin_deflection(default_params, vx):
    """Eq. 17-18, 22: the spin deflection's input is |V_x| phi = -sgn(V_x) (yaw rate - ...),
    so a yaw-rate ramp r = q t (no camber) gives phi' = -sgn(V_x) q (t / b - (1 - e^(-b t)) /
    b^2) / sigma_alpha, b = |V_x| / sigma_alpha (reported without turn slip)."""
    tire = Tire(default_params)
    q, h = 0.8, 0.005
    for k in range(41):
        t = k * h
        out = tire.step(0.0 if k == 0 else h, ContactState(
            vx=vx, vy=0.0, omega=vx / 0.3, gamma=0.0, yaw_rate=q * t, fz=4000.0))
        b = abs(vx) / out.sigma_alpha
        v = -math.copysign(1.0, vx) * q * (t / b + math.expm1(-b * t) / (b * b))
        assert out.phi_t == pytest.approx(v / out.sigma_alpha, rel=1e-9, abs=1e-15)
    assert abs(out.phi_t) > 1e-3


def test_a_saved_state_restored_mid_ramp_continues_the_exact_solution(default_params):
    """TireState: "copy it to save and restore": restored mid-ramp, the tyre goes on as if
    never interrupted, the input history (first-order hold) included; pure lateral slip, so
    the longitudinal deflection u stays exactly 0 throughout."""
    tire = Tire(default_params)
    first = _ramp(tire, 20, 0.005, 0.5, True)
    saved = tire.get_state()
    assert saved.u == 0.0 and saved.a_prev is not None
    q, h = 0.5, 0.005

    def cont():
        outs = []
        for k in range(21, 41):
            cs = ContactState(vx=V, vy=q * k * h, omega=V / first[0][1].re, gamma=0.0,
                              yaw_rate=0.0, fz=4000.0)
            outs.append(tire.step(h, cs))
        assert tire.state.u == 0.0
        return outs

    once = cont()
    tire.set_state(saved)
    again = cont()
    assert [o.alpha_t for o in again] == [o.alpha_t for o in once]
    t, out = 40 * h, once[-1]
    b = V / out.sigma_alpha
    v = q * (t / b + math.expm1(-b * t) / (b * b))
    assert math.tan(again[-1].alpha_t) == pytest.approx(v / out.sigma_alpha, rel=1e-9)
    assert first[-1][1].alpha_t < again[0].alpha_t
