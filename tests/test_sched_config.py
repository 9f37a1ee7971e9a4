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


@pytest.mark.parametrize("name, value", [("substep_s", 0.002), ("max_catchup_s", 2.0),
                                         ("mode", "lockstep"), ("load_source", "topic")])
def test_a_parameter_not_set_at_run_time_is_refused_naming_it(name, value):
    """README "Parameters": the 'set at run time: no' ones fail set_parameters with a reason."""
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    with pytest.raises(node_config.ConfigError, match=f"'{name}' cannot be changed at run time"):
        cfg.replace(**{name: value})


@pytest.mark.parametrize("key", ["/**", "tire_node", "/tire_node"])
def test_a_parameter_file_keyed_by_the_node_name_applies(tmp_path, key):
    """A ROS 2 parameter file applies the entries of the node's name (with or without the
    leading slash) and of the wildcard /**."""
    f = tmp_path / "p.yaml"
    f.write_text(f'"{key}":\n  ros__parameters:\n    rate_hz: 250.0\n'
                 '    wheels: [fl]\n    fl:\n      side: right\n')
    cfg = node_config.from_yaml(str(f))
    assert cfg.rate_hz == 250.0 and cfg.wheels[0].side == "right"


@pytest.mark.parametrize("value", ["true", 1, 0.0, None])
def test_a_boolean_parameter_takes_only_true_or_false(value):
    """README: "Invalid values are refused with a message naming the parameter"."""
    with pytest.raises(node_config.ConfigError, match="'step_on_input' must be true or false"):
        NodeConfig.from_values({"wheels": ("fl",), "step_on_input": value})
    assert NodeConfig.from_values({"wheels": ("fl",), "step_on_input": True}).step_on_input


@pytest.mark.parametrize("rate, ok", [(1.0, True), (5000.0, True), (10000.0, True),
                                      (0.5, False), (10001.0, False)])
def test_rate_hz_is_1_to_10000(rate, ok):
    """README parameter table: rate_hz "timer rate [Hz], 1 to 10000"."""
    if ok:
        assert NodeConfig.from_values({"wheels": ("fl",), "rate_hz": rate}).rate_hz == rate
    else:
        with pytest.raises(node_config.ConfigError, match="'rate_hz'"):
            NodeConfig.from_values({"wheels": ("fl",), "rate_hz": rate})
