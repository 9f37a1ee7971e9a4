"""examples/vehicle_cosim.py driving tire_node in lock-step (briefly): the step steer's yaw
rate against the single-track model with the tyres' trail, and the straight-line drift of
mirrored asymmetric tyres."""
import math
import os
import sys

import pytest

from .ros_harness import RosTest, rclpy  # noqa: F401  (skips without rclpy)

from tire_model import node_config, tire_properties  # noqa: E402
from tire_model.node_config import NodeConfig  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "examples"))     # the example, as a user copies it
import vehicle_cosim as vc  # noqa: E402

SIDES = {"front_left": "left", "front_right": "right", "rear_left": "left",
         "rear_right": "right"}


def config(tir="default_car.tir", sides=SIDES):
    return NodeConfig.from_values({"wheels": vc.WHEELS, "mode": "lockstep"},
                                  {w: {"tir": tir, "side": sides[w]} for w in vc.WHEELS})


@pytest.fixture
def asymmetric_tir(tmp_path):
    """Our tyre with ply steer and conicity-like offsets (Fy and Mz at zero slip)."""
    text = open(tire_properties.shipped_file("default_car.tir")).read()
    for key, value in (("PHY1", "0.003"), ("PVY1", "0.04"), ("QHZ1", "0.003")):
        lines = [ln for ln in text.splitlines() if ln.split("=")[0].strip() == key]
        assert len(lines) == 1, key
        text = text.replace(lines[0], f"{key} = {value}")
    path = tmp_path / "asymmetric.tir"
    path.write_text(text)
    return str(path)


def run_over_ros(cfg, duration, controls, extra=()):
    ros = RosTest()           # own domain; the example's client joins it via the env
    os.environ["ROS_DOMAIN_ID"] = str(ros.domain)
    params = [a for w in cfg.wheels for a in ("-p", f"{w.name}.tir:={w.tir}",
                                                "-p", f"{w.name}.side:={w.side}")]
    ros.start("-p", "mode:=lockstep", "-p", "input_reliability:=reliable",
              "-p", f"wheels:=[{','.join(vc.WHEELS)}]", *params, *extra)
    try:
        tires = vc.RosTires()
        try:
            return vc.simulate(tires, vc.make_vehicle(vc.Car(), cfg, 20.0), 0.001, duration,
                               controls)
        finally:
            tires.close()
    finally:
        ros.close()


def test_step_steer_yaw_rate_equals_single_track_with_trail():
    cfg = config()
    log = run_over_ros(cfg, 2.0, lambda t: vc.step_steer_and_stop(t, 1.0, t_steer=0.2))
    predicted = vc.single_track_yaw_rate(cfg, vc.Car(), 20.0, math.radians(1.0))
    measured = log["yaw_rate"][-1]
    print(f"yaw rate {measured:.6f} rad/s, single-track with trail {predicted:.6f} rad/s "
          f"({(measured / predicted - 1) * 100:+.3f} %)")
    assert abs(measured / predicted - 1.0) < 0.01
    assert abs(log["yaw_rate"][-1] - log["yaw_rate"][-300]) < 1e-3 * predicted   # steady


def test_mirrored_asymmetric_tyres_drive_straight(asymmetric_tir):
    cfg = config(asymmetric_tir)
    log = run_over_ros(cfg, 3.0, lambda t: vc.Controls(speed=20.0))
    drift = max(abs(y) for y in log["y"])
    print(f"lateral drift over 3 s: {drift:.3g} m")
    assert drift < 1e-3


def test_unmirrored_asymmetric_tyres_do_drift(asymmetric_tir):
    """The control of the test above (in process: the node's own message path): the same
    tyres all as the file (not mirrored) pull the car aside, so the tyre is asymmetric."""
    cfg = config(asymmetric_tir, {w: "left" for w in vc.WHEELS})
    tires = vc.InProcessTires(cfg)
    log = vc.simulate(tires, vc.make_vehicle(vc.Car(), cfg, 20.0), 0.001, 1.0,
                      lambda t: vc.Controls(speed=20.0))
    assert max(abs(y) for y in log["y"]) > 2e-3       # in 1 s (measured 4.8 mm)
