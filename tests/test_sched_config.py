"""Node parameters reach the tyres as README "Parameters" documents them.

- ``<w>.side``: "left/right from the name, else empty"; ``<w>.frame``: default ``<w>``;
- ``low_speed_damping``: "D_low of report eq. 23-24 at standstill [N s/m]": a standstill
  wheel sliding sideways at V_y meets, in its first (undeflected) step, the damping force
  alone, Fy = -D_low V_y (eq. 23-24 at V_x = 0);
- ``<w>.pressure``: "inflation pressure [Pa] for MF 6.x files; 0: the file's INFLPRES":
  0 and INFLPRES are the same tyre, another pressure is not.
"""
import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

T0 = 10**9


def test_side_and_frame_defaults_come_from_the_wheel_name():
    cfg = NodeConfig.from_values({"wheels": ("front_left", "rear_right", "spare")})
    assert [(w.side, w.frame) for w in cfg.wheels] == [
        ("left", "front_left"), ("right", "rear_right"), (None, "spare")]
    cfg = NodeConfig.from_values({"wheels": ("fl",)}, {"fl": {"side": "right", "frame": "hub"}})
    assert (cfg.wheels[0].side, cfg.wheels[0].frame) == ("right", "hub")


def _first_contact_force(path, lin, ang=(0.0, 0.0, 0.0), pos=(0.0, 0.0, 0.30)):
    raw = cdr.encode_odometry(T0, "odom", "front_left", pos, (0.0, 0.0, 0.0, 1.0), lin, ang)
    assert path.on_state("front_left", raw, T0) is not None
    path.advance_to(T0)
    for _, kind, r in path.outputs():
        if kind == "contact_wrench":
            return cdr.decode_wrench_stamped(r)[2]


@pytest.mark.parametrize("d_low", [0.0, 770.0, 2000.0])
def test_low_speed_damping_is_the_standstill_damping_force(d_low):
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "low_speed_damping": d_low,
                                  "load_source": "topic"})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    assert path.set_load("front_left", 4000.0)
    vy = 0.01                                        # [m/s], standstill: V_x = 0, no spin
    fx, fy, fz = _first_contact_force(path, (0.0, vy, 0.0))
    assert fz == 4000.0
    assert fy == pytest.approx(-d_low * vy, rel=1e-5, abs=1e-9)


def test_pressure_zero_is_the_files_inflpres():
    from .conftest import shared_path
    tir = shared_path("tir", "MagicFormula61_Parameters.tir")
    forces = {}
    for p in (0.0, None, 1.3):
        cfg0 = NodeConfig.from_values({"wheels": ("front_left",)}, {"front_left": {"tir": tir}})
        inflpres = node_config.load_tires(cfg0)["front_left"].INFLPRES
        pa = 0.0 if p == 0.0 else (inflpres if p is None else p * inflpres)
        cfg = NodeConfig.from_values({"wheels": ("front_left",), "load_source": "topic"},
                                     {"front_left": {"tir": tir, "pressure": pa}})
        path = MessagePath(cfg, node_config.load_tires(cfg))
        assert path.set_load("front_left", 5000.0)
        # a slipping, cornering wheel: pressure acts on Fx, Fy and Mz
        forces[p] = _first_contact_force(path, (15.0, -1.0, 0.0), (0.0, 15.5 / 0.31, 0.0))
    assert forces[0.0] == forces[None]
    assert forces[1.3] != forces[0.0]
