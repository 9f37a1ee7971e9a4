"""tire-bag: golden-bag regression, determinism, format check, and a live round trip."""
import dataclasses
import os
import shutil
import signal
import subprocess
import sys

import pytest

for _module in ("rosbags", "yaml"):
    pytest.importorskip(_module, reason=f"{_module} not installed: pip install "
                        "'tire_model[bags]' (scripts/setup.sh installs it)")

from tire_model.cli import bag  # noqa: E402

from tire_model.ros import bag_files  # noqa: E402

from tire_model import node_config, tire_properties  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GOLDEN = os.path.join(ROOT, "tests", "data", "golden_report")
OUTPUT_TOPICS = [f"/wheels/{w}/{k}" for w in ("front_left", "front_right")
                 for k in ("wrench", "contact_wrench", "slip")]
INPUT_TOPICS = ["/wheels/front_left/state", "/wheels/front_right/state"]


@pytest.fixture(scope="module")
def cfg():
    return node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))


@pytest.fixture(scope="module")
def replayed(tmp_path_factory, cfg):
    out = str(tmp_path_factory.mktemp("replay") / "out")
    bag_files.replay(GOLDEN, cfg, out, progress=False)
    return out


def test_golden_bag_regression(replayed, capsys):
    """Regression test: compares this code's outputs with the ones it produced when the
    golden bag was made (scripts/make_golden_bag.py); the physics is tested elsewhere."""
    assert bag.main(["compare", GOLDEN, replayed, "--topics", *OUTPUT_TOPICS]) == 0
    out = capsys.readouterr().out
    assert "801 matched, 0 only in A, 0 only in B" in out


def test_golden_bag_detects_a_changed_coefficient(tmp_path, cfg):
    tir = tmp_path / "changed.tir"
    tir.write_text(open(tire_properties.shipped_file("default_car.tir")).read().replace(
        "PKY1                     = -17.0", "PKY1                     = -16.8"))
    changed = dataclasses.replace(cfg, wheels=tuple(dataclasses.replace(w, tir=str(tir))
                                                    for w in cfg.wheels))
    out = str(tmp_path / "out")
    bag_files.replay(GOLDEN, changed, out, progress=False)
    comp = bag_files.compare(GOLDEN, out, OUTPUT_TOPICS)
    assert comp.regression()
    fy = comp.fields[("/wheels/front_left/contact_wrench", "wrench.force.y")]
    assert fy.max_abs > 10.0                       # tens of newtons of lateral force
    assert bag.main(["compare", GOLDEN, out, "--topics", *OUTPUT_TOPICS]) == 1


def test_replay_is_deterministic(tmp_path, cfg, replayed):
    again = str(tmp_path / "again")
    bag_files.replay(GOLDEN, cfg, again, progress=False)
    comp = bag_files.compare(replayed, again, atol=0.0, rtol=0.0)
    assert not comp.regression() and sum(comp.matched.values()) == 4806


def test_bags_pass_the_jazzy_format_check(tmp_path, cfg, replayed):
    assert bag_files.check(GOLDEN) == []
    assert bag_files.check(replayed) == []
    sq = str(tmp_path / "sq")
    bag_files.replay(GOLDEN, cfg, sq, storage="sqlite3", progress=False)
    assert bag_files.check(sq) == []
    assert not bag_files.compare(replayed, sq, atol=0.0, rtol=0.0).regression()


def test_format_check_finds_problems(tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(GOLDEN, broken)
    meta = broken / "metadata.yaml"
    meta.write_text(meta.read_text().replace("version: 9", "version: 5").replace(
        "RIHS01_8dc3", "RIHS01_0000", 1))
    problems = bag_files.check(str(broken))
    assert any("version 5" in p for p in problems)
    assert any("type_description_hash" in p for p in problems)
    assert bag.main(["check", str(broken)]) == 1


def test_bad_bag_and_config(tmp_path, capsys):
    assert bag.main(["replay", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot open" in capsys.readouterr().err
    cfgfile = tmp_path / "c.yaml"
    cfgfile.write_text("/**:\n  ros__parameters:\n    rate_hz: 500\n")
    assert bag.main(["replay", GOLDEN, "--config", str(cfgfile), "--out",
                     str(tmp_path / "o2")]) == 2
    assert "rate_hz" in capsys.readouterr().err


def test_config_yaml_matches_node_defaults(cfg):
    assert cfg.rate_hz == 100.0 and cfg.wheel("rear_right").side == "right"
    assert tuple(cfg.wheel_names) == node_config.DEFAULT_WHEELS


def test_live_node_recorded_equals_offline_replay(tmp_path, replayed):
    """Play the golden inputs into tire_node on /clock, record its outputs, compare."""
    pytest.importorskip("rclpy")
    from .ros_harness import _domains, ros_env
    env = ros_env(next(_domains) % 200 + 1)
    py = sys.executable
    node = subprocess.Popen([py, "-m", "tire_model.ros.node", "--ros-args", "--params-file",
                             tire_properties.shipped_file("car4.yaml"), "-p", "use_sim_time:=true",
                             "-p", "input_reliability:=reliable"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    recorded = str(tmp_path / "recorded")
    rec = subprocess.Popen([py, "-m", "tire_model.cli.bag", "record", recorded, "--topics",
                            *OUTPUT_TOPICS, "--discovery", "20"], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        play = subprocess.run([py, "-m", "tire_model.cli.bag", "play", GOLDEN, "--clock",
                               "--topics", *INPUT_TOPICS, "--discovery", "20"], env=env,
                              capture_output=True, text=True, timeout=120)
        assert play.returncode == 0, play.stderr
    finally:
        rec.send_signal(signal.SIGINT)
        rec_out = rec.communicate(timeout=30)[0]
        node.send_signal(signal.SIGINT)
        node_out = node.communicate(timeout=30)[0]
    assert rec.returncode == 0, rec_out
    assert node.returncode == 0, node_out
    comp = bag_files.compare(replayed, recorded, OUTPUT_TOPICS, atol=1e-9, rtol=1e-9)
    worst = max(d.max_abs for d in comp.fields.values())
    matched = sum(comp.matched.values())
    print(f"live vs offline: {matched} messages matched by stamp, largest difference "
          f"{worst:.3g}; only offline {sum(len(v) for v in comp.missing.values())}, only "
          f"live {sum(len(v) for v in comp.extra.values())}")
    assert not comp.regression(allow_missing=True)
    assert matched >= 0.9 * 4806                 # a few /clock messages may be lost
