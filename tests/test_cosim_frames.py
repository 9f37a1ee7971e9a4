"""Wheel frames that spin with the wheel (a URDF wheel link): the same forces as a
non-spinning (knuckle) frame with the same motion, to floating-point rounding."""
import math

from tire_model import frames
from tire_model.tire_grid import TireGrid, sample_from_wheel_state, wheel_frame_wrench
from tire_model.transient import Tire

MS = 1_000_000


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def test_spinning_wheel_frame_gives_the_same_forces(default_params):
    grids = [TireGrid({"w": Tire(default_params, side="left")}, 0.001) for _ in range(2)]
    yaw, gamma, omega, worst = 0.3, math.radians(2.0), 50.0, 0.0
    theta = 0.0
    for k in range(400):
        t = k * 1e-3
        steer = math.radians(4.0) * math.sin(2 * math.pi * t / 0.2)
        q_knuckle = quat_mul((0.0, 0.0, math.sin((yaw + steer) / 2), math.cos((yaw + steer) / 2)),
                             (math.sin(gamma / 2), 0.0, 0.0, math.cos(gamma / 2)))
        v_world = (16.0 * math.cos(yaw), 16.0 * math.sin(yaw), 0.01 * math.sin(40 * t))
        R = frames.quat_to_matrix(*q_knuckle)
        lin = frames.rotate_t(R, v_world)
        ang = (0.0, omega + 5.0 * math.sin(30 * t), 0.7)      # spin + carrier rates
        q_spin = quat_mul(q_knuckle, (0.0, math.sin(theta / 2), 0.0, math.cos(theta / 2)))
        Ry = frames.quat_to_matrix(0.0, math.sin(theta / 2), 0.0, math.cos(theta / 2))
        pos = (16.0 * t, 0.8, 0.30)
        samples = [sample_from_wheel_state(k * MS, pos, q_knuckle, lin, ang, 0.3165),
                   sample_from_wheel_state(k * MS, pos, q_spin, frames.rotate_t(Ry, lin),
                                           frames.rotate_t(Ry, ang), 0.3165)]
        theta += ang[1] * 1e-3
        outs = []
        for g, s in zip(grids, samples):
            g.add_sample("w", s)
            g.advance_to(k * MS)
            ch = g.wheels["w"]
            f, m = wheel_frame_wrench(ch.output, ch.sample)
            outs.append((ch.output, f, m))
        (o0, f0, m0), (o1, f1, m1) = outs
        # contact-frame forces: equal; wheel-frame wrench: the spinning frame's, turned back
        for a, b in zip(o0.force + o0.moment, o1.force + o1.moment):
            assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
        for a, b in zip(f0 + m0, frames.rotate(Ry, f1) + frames.rotate(Ry, m1)):
            assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-8)
            worst = max(worst, abs(a - b))
    assert abs(o0.fy) > 100.0 and o0.fz > 1000.0          # a loaded, cornering tyre
    print(f"spinning vs knuckle frame: worst wrench difference {worst:.3g} N, N m")
