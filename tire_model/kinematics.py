"""Wheel state to contact kinematics over a flat road (report section 2, eq. 1-3).

The road is the plane z = ``road_height`` of the world frame (REP 103: x forward, y left,
z up). Inputs are world-frame vectors: wheel centre position, the rotation matrix of the
wheel frame (its y axis is the spin axis), the velocity of the wheel centre and the angular
velocity of the wheel body (spin included). :mod:`tire_model.frames` documents the frames.

Output is a :class:`ContactState`: what the transient model and the Magic Formula need,
plus the contact frame for reducing the wrench to the wheel centre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .jit import njit


@dataclass
class ContactState:
    """Kinematic state of one tyre at its contact point C (ISO-W contact frame).

    Velocities in m/s, angles in rad, rates in rad/s, load in N, lengths in m.
    """

    vx: float            # V_x^C: wheel-centre velocity along contact x
    vy: float            # V_y^C: wheel-centre velocity along contact y
    omega: float         # wheel spin about its axis (forward rolling > 0)
    gamma: float         # inclination (camber) angle, right-hand about contact x
    yaw_rate: float      # yaw rate of the wheel carrier about the road normal
    fz: float | None = None          # vertical load; None: from deflection (Tire decides)
    penetration: float = 0.0         # R0 minus the centre height along the wheel plane
    penetration_rate: float = 0.0
    # Contact frame in world coordinates (columns x_c, y_c, z_c) and the vector from the
    # wheel centre to C in contact-frame coordinates; identity / straight down by default.
    rotation: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    centre_to_contact: tuple[float, float, float] | None = None

    def slip_velocity_x(self, re: float) -> float:
        """V_sx^C = V_x - omega * R_e [m/s] (report eq. 6-7)."""
        return self.vx - self.omega * re


@njit
def kinematic_slips(vx: float, vy: float, vsx: float) -> tuple[float, float]:
    """(kappa, alpha) from velocities: report eq. 1 and 2 with |V_x| in the denominator.

    kappa = -V_sx / |V_x|, tan(alpha) = V_y / |V_x|; both undefined at V_x = 0, where
    they are returned as 0 (the transient model does not use them there).
    """
    ax = abs(vx)
    if ax < 1e-9:
        return 0.0, 0.0
    return -vsx / ax, math.atan(vy / ax)


@njit
def spin_slip_rate_term(vx: float, omega: float, gamma: float, yaw_rate: float,
                        eps_gamma: float = 0.0) -> float:
    """|V_x| * phi: the input of the spin-deflection ODE (report eq. 17-18) [rad/s].

    phi = -(yaw_rate - (1 - eps_gamma) * omega * sin(gamma)) / V_x (eq. 17); multiplied by
    |V_x| it stays defined at standstill.
    """
    sign = 1.0 if vx >= 0.0 else -1.0
    return -sign * (yaw_rate - (1.0 - eps_gamma) * omega * math.sin(gamma))


def contact_values(px, py, pz, ex, ey, ez, vx_w, vy_w, vz_w, wx, wy, wz,
                   unloaded_radius: float, road_height: float):
    """Contact kinematics of a wheel over the flat road, as plain floats (compiled as
    :data:`contact_values_c` for the wheel-state path; :func:`contact_from_wheel` wraps it).

    ``p*`` wheel-centre position [m], ``e*`` the spin axis (wheel y, unit), ``v*_w``
    wheel-centre velocity [m/s], ``w*`` angular velocity of the wheel body [rad/s], all in
    the world frame. Returns (V_x, V_y, omega, gamma, yaw_rate, penetration,
    penetration_rate, x_c x, x_c y, r_x, r_y, r_z): the ContactState numbers, the contact
    heading x_c = (x_c x, x_c y, 0) in the world, and the centre-to-contact vector in
    contact axes. The contact frame: x = wheel heading projected on the road (spin axis x
    road normal), z = road normal, y = z x x (report figure 1; ISO-W).
    """
    # x_c = e_y x up = (ey, -ex, 0) normalised; y_c = up x x_c. The norm by libm's hypot,
    # which numba calls: CPython's math.hypot has its own algorithm, which differs in the
    # last bit now and then, and the plain and the compiled run must give the same numbers
    nx = float(np.hypot(ex, ey))
    if nx < 1e-9:
        raise ValueError("wheel spin axis is normal to the road: no rolling direction")
    xcx, xcy = ey / nx, -ex / nx
    ycx, ycy = -xcy, xcx
    sin_g = max(-1.0, min(1.0, ez))
    gamma = math.asin(sin_g)
    # in-plane "up" of the wheel: up - sin_g e_y, normalised; its z component is cos(gamma)
    ux, uy, uz = -sin_g * ex, -sin_g * ey, 1.0 - sin_g * ez
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / un, uy / un, uz / un
    reach = (pz - road_height) / uz             # centre to road along the wheel plane
    dx, dy, dz = -reach * ux, -reach * uy, -reach * uz   # centre -> contact point, world
    omega = wx * ex + wy * ey + wz * ez
    return (vx_w * xcx + vy_w * xcy, vx_w * ycx + vy_w * ycy, omega, gamma,
            # carrier yaw b from w = a e_y + b z + c x_c (e_y . z = sin_g: not orthogonal)
            (wz - omega * sin_g) / (1.0 - sin_g * sin_g),
            unloaded_radius - reach, -vz_w / uz, xcx, xcy,
            dx * xcx + dy * xcy, dx * ycx + dy * ycy, dz)


contact_values_c = njit(contact_values)


def contact_rotation(xcx: float, xcy: float) -> tuple:
    """World-from-contact rotation (rows; columns x_c, y_c, z_c) of a contact heading."""
    return ((xcx, -xcy, 0.0), (xcy, xcx, 0.0), (0.0, 0.0, 1.0))


def contact_from_wheel(position, rotation, velocity, angular_velocity, unloaded_radius: float,
                       road_height: float = 0.0) -> ContactState:
    """Contact kinematics of a wheel over the flat road (:func:`contact_values`).

    ``position`` [m], ``velocity`` [m/s], ``angular_velocity`` [rad/s]: 3-vectors in the
    world frame; ``rotation``: 3x3 world-from-wheel rotation (columns = wheel axes).
    """
    v = contact_values(*(float(c) for c in position),
                       *(float(rotation[i][1]) for i in range(3)),      # spin axis (wheel y)
                       *(float(c) for c in velocity), *(float(c) for c in angular_velocity),
                       unloaded_radius, road_height)
    return ContactState(vx=v[0], vy=v[1], omega=v[2], gamma=v[3], yaw_rate=v[4],
                        penetration=v[5], penetration_rate=v[6],
                        rotation=contact_rotation(v[7], v[8]), centre_to_contact=v[9:12])


def contact_from_slips(v_abs: float, kappa: float, alpha: float, gamma: float, fz: float,
                       re: float, loaded_radius: float | None = None) -> ContactState:
    """A test-rig contact state with prescribed kinematic slips (report section 4).

    The wheel centre moves at ``v_abs`` [m/s] at slip angle ``alpha`` (V_x = |V| cos alpha,
    V_y = |V| sin alpha, so tan(alpha) = V_y / V_x), and spins so that kappa holds:
    omega * R_e = V_x + kappa |V_x| (eq. 1). ``fz`` is prescribed.
    """
    vx = v_abs * math.cos(alpha)
    vy = v_abs * math.sin(alpha)
    omega = (vx + kappa * abs(vx)) / re
    r = re if loaded_radius is None else loaded_radius
    return ContactState(vx=vx, vy=vy, omega=omega, gamma=gamma, yaw_rate=0.0, fz=fz,
                        centre_to_contact=(0.0, r * math.sin(gamma), -r * math.cos(gamma)))


def upright_wheel_state(v_abs: float, alpha: float, kappa: float, centre_height: float,
                        re: float, x: float = 0.0, y: float = 0.0):
    """The wheel state (as ``nav_msgs/Odometry`` carries it) that gives prescribed slips.

    An upright wheel whose centre moves along world x at ``v_abs`` [m/s] with its heading
    turned by -alpha, so that tan(alpha) = V_y / V_x in the contact frame, spinning so that
    kappa holds (eq. 1 with rolling radius ``re`` [m]). Returns (position, quaternion xyzw,
    linear velocity, angular velocity), the velocities expressed in the wheel frame: the
    inverse of :func:`contact_from_wheel` for this case.
    """
    yaw = -alpha
    vx = v_abs * math.cos(alpha)
    return ((x, y, centre_height), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
            (v_abs * math.cos(yaw), -v_abs * math.sin(yaw), 0.0),
            (0.0, (vx + kappa * abs(vx)) / re, 0.0))
