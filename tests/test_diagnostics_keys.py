"""The /diagnostics key values and the per-wheel defaults as the README documents them
(README "Diagnostics key values" and "Parameters"), offline (no ROS graph)."""
import math

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

from .test_readme_tables import table_after

MS = 1_000_000
T0 = 7_000 * MS
WHEELS = ("front_left", "front_right")


def _state(w, k, frame=None):
    st = upright_wheel_state(12.0, math.radians(2.0), 0.02, 0.3165 - 0.018, 0.305, 12.0 * k * 1e-3,
                             0.8 if "left" in w else -0.8)
    return cdr.encode_odometry(T0 + k * MS, "odom", frame or w, *st)


def _lockstep_path():
    cfg = NodeConfig.from_values({"wheels": WHEELS, "mode": "lockstep"})
    return MessagePath(cfg, node_config.load_tires(cfg))


def _documented_keys():
    keys = set()
    for cell, _ in table_after("### Diagnostics key values", "key"):
        keys |= {k.strip().strip("`") for k in cell.split(",")}
    return keys


def test_the_keys_are_the_documented_ones():
    path = _lockstep_path()
    _, _, before = path.status("front_left", 0)
    path.on_state("front_left", _state("front_left", 0, frame="elsewhere"), None)   # rejected
    for k in range(5):
        for w in WHEELS:
            path.on_state(w, _state(w, k), None)
        path.advance_lockstep()
    path.outputs()
    _, _, after = path.status("front_left", 0)
    per_kind = {k for k in after if k.startswith("rejected_")}
    assert per_kind == {"rejected_child_frame_id"}
    documented = _documented_keys() - {"ticks"}          # added by the node, not the path
    output_keys = {"fz", "fx", "fy", "mz", "kappa", "alpha", "flags"}
    assert set(after) - per_kind | {"rejected_<kind>"} == documented
    assert set(before) | {"rejected_<kind>"} == documented - output_keys   # "the last seven"


def test_model_time_is_the_outputs_stamp_in_integer_nanoseconds():
    path = _lockstep_path()
    assert path.status("front_left", 0)[2]["model_time"] is None        # before the first step
    for k in range(20):
        for w in WHEELS:
            path.on_state(w, _state(w, k), None)
        path.advance_lockstep()
    values = path.status("front_right", 0)[2]
    stamps = {cdr.decode_wrench_stamped(raw)[0] for _, kind, raw in path.outputs()
              if kind in ("wrench", "contact_wrench")}
    assert values["model_time"] == T0 + 19 * MS and isinstance(values["model_time"], int)
    assert stamps == {T0 + 19 * MS}
    assert values["received"] == 20 and values["rejected"] == 0 and values["mode"] == "lockstep"


def test_in_timer_mode_model_time_runs_with_the_ticks_before_any_input():
    cfg = NodeConfig.from_values({"wheels": WHEELS})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    assert path.status("front_left", T0)[2]["model_time"] is None      # before the first tick
    path.advance_to(T0 + 5 * MS + 300)                                   # a tick, no input
    values = path.status("front_left", T0 + 5 * MS + 300)[2]
    assert values["model_time"] == T0 + 5 * MS and values["model_steps"] == 0   # 1 ms grid
    assert not any(k in values for k in ("fz", "fx", "flags"))


def test_wheel_defaults_side_from_the_name_and_an_empty_frame_is_the_wheel():
    cfg = NodeConfig.from_values(
        {"wheels": ["front_right", "rear_left", "spare"]},
        {"front_right": {"frame": ""}, "rear_left": {"frame": "hub_rl"}})
    got = {w.name: (w.side, w.frame) for w in cfg.wheels}
    assert got == {"front_right": ("right", "front_right"), "rear_left": ("left", "hub_rl"),
                   "spare": (None, "spare")}


def test_the_node_adds_ticks_and_the_documented_keys_are_all_it_sends():
    """In process, never spun: the node's /diagnostics values are the message path's plus
    ``ticks`` (README "Diagnostics key values")."""
    import os

    import pytest
    rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
    from rclpy.context import Context
    from rclpy.parameter import Parameter

    from tire_model.ros.node import TireNode
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get("TIRE_TEST_DOMAIN_BASE", 0)))
    node = TireNode(context=ctx, namespace=f"/review5_diag_keys_{os.getpid()}",
                    parameter_overrides=[Parameter("wheels", value=list(WHEELS))])
    try:
        sent = []
        node.diag_pub = type("P", (), {"publish": lambda self, m: sent.append(m)})()
        node.timer.callback()
        node.timer.callback()
        node._publish_diagnostics()
        keys = {kv.key: kv.value for kv in sent[0].status[0].values}
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    assert keys["ticks"] == "2"
    assert set(keys) | {"rejected_<kind>"} == _documented_keys() - {
        "fz", "fx", "fy", "mz", "kappa", "alpha", "flags"}             # no output yet
