"""tire-bag replay in lock-step: the node's lock-step rules offline, equal to the timer-mode
golden outputs when the inputs are on the grid and the input hold is the same."""
import dataclasses

import pytest

from .test_bag import GOLDEN, OUTPUT_TOPICS

pytest.importorskip("rosbags", reason="rosbags not installed: run scripts/test.sh")
from tire_model import node_config, tire_properties  # noqa: E402
from tire_model.ros import bag_files  # noqa: E402


def test_lockstep_replay_equals_the_golden_bag(tmp_path):
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    cfg = dataclasses.replace(cfg, mode="lockstep", input_hold="first_order",
                              wheels=tuple(w for w in cfg.wheels if w.name.startswith("front")))
    out = str(tmp_path / "lockstep")
    res = bag_files.replay(GOLDEN, cfg, out, progress=False)
    assert res["outputs"] == 6 * 801            # one per input step, the first one included
    comp = bag_files.compare(GOLDEN, out, OUTPUT_TOPICS)
    assert not comp.regression() and sum(comp.matched.values()) == 6 * 801
