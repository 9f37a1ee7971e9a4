"""tire-bag: golden-bag regression, determinism, format check, and a live round trip."""
import dataclasses
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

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


def test_golden_bag_detects_a_changed_coefficient(tmp_path, cfg, capsys):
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
    capsys.readouterr()
    assert bag.main(["compare", GOLDEN, out, "--quiet"]) == 1     # inputs not compared
    verdict = capsys.readouterr().out.splitlines()[-1]
    assert verdict.startswith("tire-bag compare: REGRESSION in ")
    assert "/wheels/front_left/contact_wrench wrench.force.y" in verdict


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
    assert bag.main(["check", str(broken), "--quiet"]) == 2


def test_bad_bag_and_config(tmp_path, capsys):
    assert bag.main(["replay", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    assert "nope: no such bag folder" in capsys.readouterr().err
    cfgfile = tmp_path / "c.yaml"
    cfgfile.write_text("/**:\n  ros__parameters:\n    rate_hz: 500\n")
    assert bag.main(["replay", GOLDEN, "--config", str(cfgfile), "--out",
                     str(tmp_path / "o2")]) == 2
    assert "rate_hz" in capsys.readouterr().err


def test_readme_sequence_gives_no_false_alarm(replayed, capsys):
    """record -> replay -> compare: the recording holds inputs and outputs, the replay only
    outputs. compare compares the topics both hold, says which, and exits 0."""
    assert bag.main(["compare", GOLDEN, replayed, "--quiet"]) == 0
    out = capsys.readouterr().out
    assert f"compared 6 topics: {', '.join(sorted(OUTPUT_TOPICS))}" in out
    assert f"not compared, only in A: {', '.join(sorted(INPUT_TOPICS))}" in out
    assert "tire-bag compare: OK, 4806 messages on 6 topics" in out


def test_compare_names_a_missing_output_topic(tmp_path, cfg, capsys):
    """A replay that lost a wheel's output topic is a regression, named as such."""
    one = dataclasses.replace(cfg, wheels=(cfg.wheel("front_left"),))
    out = str(tmp_path / "fl")
    bag_files.replay(GOLDEN, one, out, progress=False)
    assert bag.main(["compare", GOLDEN, out, "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "/wheels/front_right/wrench: MISSING from B" in text
    assert "/wheels/front_right/slip (missing topic)" in text


def test_info_like_ros2_bag_info(capsys):
    assert bag.main(["info", GOLDEN]) == 0
    out = capsys.readouterr().out
    assert "Storage id:        mcap" in out and "Messages:          6408" in out
    assert "Topic: /wheels/front_left/state" in out and "Count: 801" in out


def test_config_yaml_matches_node_defaults(cfg):
    assert cfg.rate_hz == 100.0 and cfg.wheel("rear_right").side == "right"
    assert tuple(cfg.wheel_names) == node_config.DEFAULT_WHEELS


def _start_collecting(proc):
    """Lines of a subprocess's output, collected by a thread (the pipe never fills)."""
    lines = []
    thread = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    thread.start()
    return lines, thread


def _wait_for_line(lines, text, timeout, proc):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if any(text in line for line in list(lines)):
            return
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    raise AssertionError(f"no {text!r} within {timeout} s:\n{''.join(lines)}")


def test_live_node_recorded_equals_offline_replay(tmp_path, replayed):
    """Play the golden inputs into tire_node on /clock, record its outputs, compare: every
    one of the 4806 messages, exactly, though the node's Python stops for 0.5 s and then its
    whole process for 1.5 s during the playback."""
    pytest.importorskip("rclpy")
    from .ros_harness import _domains, held_fds, ros_env
    env = ros_env(next(_domains) % 200 + 1)
    py = sys.executable
    stall = tmp_path / "stall"
    node_env = dict(env, TIRE_GIL_STALL_FILE=str(stall), PYTHONPATH=os.pathsep.join(
        [os.path.join(ROOT, "tests", "gil_stall")] + [p for p in [env.get("PYTHONPATH")] if p]))
    node = subprocess.Popen([py, "-m", "tire_model.ros.node", "--ros-args", "--params-file",
                             tire_properties.shipped_file("car4.yaml"), "-p", "use_sim_time:=true",
                             "-p", "input_reliability:=reliable"], env=node_env,
                            pass_fds=held_fds(env),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    recorded = str(tmp_path / "recorded")
    rec = subprocess.Popen([py, "-m", "tire_model.cli.bag", "record", recorded, "--topics",
                            *OUTPUT_TOPICS, "--discovery", "20"], env=env,
                           pass_fds=held_fds(env),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rec_lines, rec_thread = _start_collecting(rec)
    play = None
    try:
        _wait_for_line(rec_lines, "tire-bag record: recording 6 topics", 60, rec)
        # Full speed (the default rate 1.0), and tire_node's Python stopped for 0.5 s in the
        # middle (tests/gil_stall; its middleware threads keep receiving and acknowledging),
        # as a loaded machine may leave it: without play's handshake 121 of 4806 outputs
        # differed (up to 0.22 N m); with it the node stays within two clock steps of /clock,
        # so every input is in before the tick that needs it.
        play = subprocess.Popen([py, "-m", "tire_model.cli.bag", "play", GOLDEN, "--clock",
                                 "--topics", *INPUT_TOPICS, "--discovery", "30"], env=env,
                                pass_fds=held_fds(env),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        play_lines, play_thread = _start_collecting(play)
        # play names every node subscribed to a topic it feeds: the recorder too (or, before
        # its name is discovered, _NODE_NAME_UNKNOWN_); wait for the line naming tire_node
        deadline = time.monotonic() + 60
        while not any(line.startswith("tire-bag play: /wheels/front_right/state -> ")
                      and "tire_node" in line.split(" -> ", 1)[1].replace(",", " ").split()
                      for line in list(play_lines)):
            assert time.monotonic() < deadline and play.poll() is None, "".join(play_lines)
            time.sleep(0.05)
        # 3 s into the playback, which lasts at least its 8.1 s of bag time (play waits for
        # each message's time): the stall falls inside it however long play took to start
        _wait_for_line(play_lines, "tire-bag play: playing 1602 messages", 60, play)
        time.sleep(3.0)
        stall.write_text("0.5")
        # then the whole node process stopped for 1.5 s (its middleware threads too: no
        # outputs, no acknowledgements), later in the playback: play's clock waits for it
        time.sleep(2.0)
        assert play.poll() is None, "".join(play_lines)
        node.send_signal(signal.SIGSTOP)
        time.sleep(1.5)
        node.send_signal(signal.SIGCONT)
        assert play.wait(timeout=120) == 0, "".join(play_lines)
        play_thread.join(10)
        play_out = "".join(play_lines)
        assert "handshake on /wheels/front_left/wrench, /wheels/front_right/wrench: 801 " \
               "clock steps" in play_out, play_out
        assert "WARNING" not in play_out, play_out
        assert (tmp_path / "stall.done").exists()          # the node was stalled
        print("".join(play_lines[-4:]).strip())     # waits and rate achieved (pytest -s)
    finally:
        if play is not None and play.poll() is None:
            play.kill()
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=30)
        rec_thread.join(10)
        node.send_signal(signal.SIGINT)
        node_out = node.communicate(timeout=30)[0]
    rec_out = "".join(rec_lines)
    assert rec.returncode == 0, rec_out
    assert node.returncode == 0, node_out
    assert "4806 of 4806 received messages written on 6 topics" in rec_out, rec_out
    assert "nothing dropped" in rec_out
    comp = bag_files.compare(replayed, recorded, OUTPUT_TOPICS, atol=0.0, rtol=0.0)
    assert comp.compared == OUTPUT_TOPICS
    assert all(comp.matched[t] == 801 for t in OUTPUT_TOPICS), comp.matched
    assert not comp.regression(), {k: (d.max_abs, d.violations) for k, d in comp.fields.items()
                                   if d.violations}


def test_play_waits_for_the_node_and_says_so(tmp_path):
    """With no tire_node in the graph, play fails after its timeout with a clear message
    naming the node it waited for."""
    pytest.importorskip("rclpy")
    from .ros_harness import _domains, held_fds, ros_env
    env = ros_env(next(_domains) % 200 + 1)
    play = subprocess.run([sys.executable, "-m", "tire_model.cli.bag", "play", GOLDEN,
                           "--clock", "--topics", *INPUT_TOPICS, "--discovery", "1.5"],
                          env=env, pass_fds=held_fds(env), capture_output=True, text=True,
                          timeout=60)
    assert play.returncode == 2, play.stderr
    lines = play.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in play.stderr
    assert "not played: after 1.5 s, no subscription of node 'tire_node'" in lines[0]
    assert GOLDEN in lines[0]
