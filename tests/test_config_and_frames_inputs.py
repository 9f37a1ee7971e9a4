"""Inputs the node is configured or fed with, checked against their documented meaning.

- a wheel's ``frame`` parameter names the child_frame_id its states must carry (README
  "ROS 2 node"), whatever the wheel is called;
- a double parameter outside its closed range is refused, and NaN is outside every range;
- ``carcass_stiffness_x`` / ``_y`` are C_Fx / C_Fy of report eq. 28-29: sigma_kappa =
  K_xk / C_Fx, sigma_alpha = |K_ya| / C_Fy (K from the Magic Formula, checked against MFeval
  in test_oracle.py);
- an orientation quaternion within the tolerance of unit norm gives a rotation (an orthonormal
  matrix, determinant +1); a NaN quaternion is refused.
"""
import math

import pytest

from tire_model import frames, magic_formula as mf, node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import ConfigError, NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

T0 = 100 * 10**9


def _state(child):
    p, q, v, w = upright_wheel_state(16.6, 0.05, 0.02, 0.30, 0.305)
    return cdr.encode_odometry(T0, "odom", child, p, q, v, w)


def test_child_frame_is_the_configured_frame_not_the_wheel_name():
    cfg = NodeConfig.from_values({"wheels": ("front_left",)},
                                 {"front_left": {"frame": "fl_wheel_link"}})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    assert path.on_state("front_left", _state("fl_wheel_link"), T0) is not None
    assert path.on_state("front_left", _state("front_left"), T0) is None
    assert path.stats["front_left"].rejected == {"child_frame_id": 1}


@pytest.mark.parametrize("name", ["rate_hz", "substep_s", "friction_scale", "road_height",
                                  "low_speed_damping", "input_timeout_s"])
def test_nan_is_outside_every_range(name):
    with pytest.raises(ConfigError, match=name):
        NodeConfig.from_values({name: math.nan})
    cfg = NodeConfig.from_values({})
    if name in node_config.RUNTIME:
        with pytest.raises(ConfigError, match=name):
            cfg.replace(**{name: math.nan})


def test_carcass_stiffnesses_are_eq28_29_each_in_its_direction(default_params):
    cfx, cfy = 4.0e5, 1.5e5
    cfg = NodeConfig.from_values({"wheels": ("w",), "relaxation": "pacejka",
                                  "carcass_stiffness_x": cfx, "carcass_stiffness_y": cfy})
    tire = node_config.make_tire(cfg, "w", default_params)
    c = tire.coeffs
    for fz in (2000.0, 4000.0, 6000.0):
        dfz = (fz - c.FZ0P) / c.FZ0P
        sk, sa = tire.sigmas(fz, 0.0)
        assert sk == pytest.approx(mf.slip_stiffness_x(c, fz, dfz) / cfx, rel=1e-12)
        assert sa == pytest.approx(abs(mf.cornering_stiffness(c, fz, 0.0)) / cfy, rel=1e-12)


@pytest.mark.parametrize("scale", [1.0 - 9e-4, 1.0 + 9e-4])
def test_a_nearly_unit_quaternion_gives_a_rotation(scale):
    q = [scale * x for x in (0.3, -0.2, 0.5, math.sqrt(1 - 0.09 - 0.04 - 0.25))]
    R = frames.quat_to_matrix(*q)
    for i in range(3):
        for j in range(3):
            dot = sum(R[i][k] * R[j][k] for k in range(3))
            assert dot == pytest.approx(1.0 if i == j else 0.0, abs=1e-14)
    det = (R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1])
           - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
           + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]))
    assert det == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("q", [(math.nan, 0, 0, 1), (0, 0, 0, math.nan), (math.inf, 0, 0, 1)])
def test_a_non_finite_quaternion_is_refused(q):
    with pytest.raises(ValueError, match="norm"):
        frames.quat_to_matrix(*q)
