"""Which outputs count as "inputs outside the .tir validity ranges" (README flag table and
/diagnostics), one file range at a time, through the message path.

Bits 1-16 (fz_above_max, fz_below_min, kappa_limited, alpha_limited, gamma_limited) say an
input was limited to the file's range: each one alone makes the outputs count as limited
and is named in the status. Bit 32 (low_speed: |Vx| below VXLOW, a regime, not a range) and
the transient model's bits (64-256) do not. default_car.tir: FZMIN 200 N, FZMAX 10000 N,
KPUMAX 1.5, VXLOW 1 m/s.
"""
import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

MS = 1_000_000
T0 = 20 * 10**9


def _run(fz, vx, kappa):
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "load_source": "topic"})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    p = path.tir["front_left"]
    assert (p.FZMIN, p.FZMAX, p.KPUMAX, p.VXLOW) == (200.0, 10000.0, 1.5, 1.0)
    assert path.set_load("front_left", fz)
    omega = vx * (1.0 + kappa) / 0.31          # about the rolling radius: kappa about kappa
    for k in range(0, 501, 10):
        t = T0 + k * MS
        raw = cdr.encode_odometry(t, "odom", "front_left", (0.0, 0.0, 0.30),
                                  (0.0, 0.0, 0.0, 1.0), (vx, 0.0, 0.0), (0.0, omega, 0.0))
        assert path.on_state("front_left", raw, t) is not None
        path.advance_to(t)
        path.outputs()
    return path.status("front_left", T0 + 500 * MS)


@pytest.mark.parametrize("fz, vx, kappa, name", [
    (12000.0, 10.0, 0.0, "fz_above_max"),
    (100.0, 10.0, 0.0, "fz_below_min"),
    (4000.0, 10.0, 2.5, "kappa_limited"),
])
def test_each_range_limit_counts_and_is_named(fz, vx, kappa, name):
    level, message, values = _run(fz, vx, kappa)
    assert values["limited_outputs"] >= 1, message
    assert f"input outside the .tir validity ranges ({name})" in message and level >= 1
    assert name in values["flags"]
    assert "airborne" not in message.split("; ")      # a light load is still on the road


def test_low_speed_is_not_a_range_limit():
    level, message, values = _run(4000.0, 0.5, 0.0)
    assert "low_speed" in values["flags"]
    assert values["limited_outputs"] == 0 and "validity ranges" not in message


def test_inside_every_range_nothing_is_limited():
    level, message, values = _run(4000.0, 10.0, 0.05)
    assert values["flags"] == "none" and values["limited_outputs"] == 0 and level == 0
