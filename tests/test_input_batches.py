"""States taken together at one tick (the node's polled inputs, a publisher faster than the
substep): handled as a batch, they give exactly the outputs of handling each one in turn."""
import math
import random

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

MS = 1_000_000
T0 = 100 * 10**9


def state(t_ns, alpha_deg, frame="odom"):
    p, q, v, w = upright_wheel_state(16.6, math.radians(alpha_deg), 0.01, 0.30, 0.305)
    return cdr.encode_odometry(t_ns, frame, "front_left", p, q, v, w)


def nan_state(t_ns):
    p, q, v, w = upright_wheel_state(16.6, 0.0, 0.01, 0.30, 0.305)
    return cdr.encode_odometry(t_ns, "odom", "front_left", p, q, (math.nan, 0.0, 0.0), w)


def run(batched, ticks):
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "substep_s": 0.001})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    outs = []
    for now, raws in ticks:
        if batched:
            path.on_states("front_left", raws, now)
        else:
            for raw in raws:
                path.on_state("front_left", raw, now)
        path.advance_to(now)
        outs.append(sorted((k, raw) for _, k, raw in path.outputs()))
    ch = path.grid.wheels["front_left"]
    return outs, path.stats["front_left"].received, ch.steps


def test_a_flood_batch_serves_what_one_by_one_serves():
    """10 states a substep, shuffled within each tick, with invalid ones (NaN, the wrong
    frame) and equal stamps: outputs equal bit for bit, every state counted received."""
    rng = random.Random(4)
    ticks = []
    for k in range(1, 200):
        raws = []
        for j in range(10):
            t = T0 + (k - 1) * MS + j * MS // 10 + rng.choice((0, 1, 100_000))
            alpha = 3.0 * math.sin(t * 1e-9 * 7.0) + rng.uniform(-0.5, 0.5)
            r = rng.random()
            raws.append(nan_state(t) if r < 0.1 else state(t, alpha))
        raws.append(raws[rng.randrange(len(raws))])            # a duplicate, same stamp
        rng.shuffle(raws)
        ticks.append((T0 + k * MS, raws))
    one, received_one, steps_one = run(False, ticks)
    batch, received_batch, steps_batch = run(True, ticks)
    assert steps_one == steps_batch > 150
    assert received_one == received_batch == sum(len(r) for _, r in ticks)
    assert one == batch


def test_a_batch_with_another_layout_is_handled_one_by_one():
    ticks = [(T0 + k * MS, [state(T0 + (k - 1) * MS, 1.0), state(T0 + (k - 1) * MS + 5, 2.0,
                                                                   frame="map")])
             for k in range(1, 20)]
    one, _, _ = run(False, ticks)
    batch, _, _ = run(True, ticks)
    assert one == batch
