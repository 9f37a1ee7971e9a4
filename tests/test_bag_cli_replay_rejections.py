"""``tire-bag replay`` on the command line, by the README: input messages the node would
reject are counted and named (a warning line), the replay is written and exits 0; with
``--strict`` they are an error: exit 2, nothing written. The bag: test_replay_schedule_by_hand's
(one state of front_left at 200 m/s, rejected as ``speed``; 18 states accepted)."""
import os

import pytest

pytest.importorskip("rosbags", reason="the bags extra (rosbags)")

from tire_model.cli import bag as bag_cli  # noqa: E402

from .test_replay_schedule_by_hand import _inputs, _write  # noqa: E402


@pytest.fixture
def bag_in(tmp_path):
    path = str(tmp_path / "in")
    _write(path, _inputs())
    return path


def test_rejected_inputs_named_and_the_replay_written(tmp_path, bag_in, capsys):
    out = str(tmp_path / "out")
    assert bag_cli.main(["replay", bag_in, "--out", out, "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "19 inputs (1 skipped)" in err and "24 outputs" in err     # 8 ticks x 3 kinds
    warning = [line for line in err.splitlines() if "WARNING" in line]
    assert len(warning) == 1 and "1 input messages skipped" in warning[0]
    assert "front_left: 1 speed" in warning[0]
    assert bag_cli.main(["check", out, "--quiet"]) == 0


def test_strict_makes_a_rejection_an_error_and_writes_nothing(tmp_path, bag_in, capsys):
    out = str(tmp_path / "out")
    assert bag_cli.main(["replay", bag_in, "--out", out, "--quiet", "--strict"]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "1 of 19 input messages" in err and "front_left: 1 speed" in err
    assert not os.path.exists(out)


def test_strict_on_clean_inputs_writes_the_replay(tmp_path, capsys):
    from .test_replay_schedule_by_hand import FL, MS, T0, _state
    path = str(tmp_path / "clean")
    _write(path, [("front_left", T0 + int(ms * MS), _state(T0 + int(ms * MS), "front_left",
                                                           0.0, 50.0)) for ms in FL])
    out = str(tmp_path / "out")
    assert bag_cli.main(["replay", path, "--out", out, "--quiet", "--strict"]) == 0
    err = capsys.readouterr().err
    assert "WARNING" not in err and "(0 skipped)" in err and os.path.isdir(out)


@pytest.mark.parametrize("rate", ["0", "-1"])
def test_play_refuses_a_rate_that_is_not_positive(rate, capsys):
    """An error (exit 2, the usage line), before any ROS graph is touched."""
    with pytest.raises(SystemExit) as exc:
        bag_cli.main(["play", "no_such_bag", "--rate", rate])
    assert exc.value.code == 2 and "--rate must be positive" in capsys.readouterr().err


def test_info_says_what_the_bag_holds(bag_in, capsys):
    """``tire-bag info`` (README: files, size, storage, distro, duration, start, end, message
    count, per topic type, count and format) of the bag written above: 13 states of
    front_left and 6 of front_right, log times 100.000 to 100.060 s."""
    assert bag_cli.main(["info", bag_in]) == 0
    out = capsys.readouterr().out
    assert "Storage id:        mcap" in out and "ROS Distro:        jazzy" in out
    assert "Duration:          0.060000000s" in out and "Messages:          19" in out
    assert "Jan 01 1970 00:01:40.000000000 (100.000000000)" in out
    assert "Jan 01 1970 00:01:40.060000000 (100.060000000)" in out
    counts = {line.split("Topic: ")[1].split()[0]: line.split("Count: ")[1].split()[0]
              for line in out.splitlines() if "Topic: " in line}
    assert counts == {"/wheels/front_left/state": "13", "/wheels/front_right/state": "6"}
    assert out.count("Serialization Format: cdr") == 2
