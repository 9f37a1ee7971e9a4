"""Optional dependencies: the one-line message names the pip extra and the rosdep / apt key of
the table in tire_model.extras' docstring (README "Install"), and the console-script guard
turns a missing optional module (only those) into that line and exit status 2. In-process:
the subprocess tests in test_install.py cover the real commands."""
import pytest

from tire_model import extras

# the docstring's table: module, pip extra, rosdep / apt key (None: pip only)
TABLE = [("matplotlib", "plot", "python3-matplotlib"), ("rosbags", "bags", None),
         ("yaml", "bags", "python3-yaml"), ("mcap", "bags", None)]


@pytest.mark.parametrize("module,extra,apt", TABLE)
def test_message_names_the_extra_and_the_system_package(module, extra, apt):
    line = extras.message("tire-x", module)
    assert "\n" not in line
    assert line.startswith("tire-x: ") and " is not installed: " in line
    assert f"pip install 'tire_model[{extra}]'" in line
    assert (apt in line) if apt else ("apt" not in line and "rosdep" not in line)


def test_yaml_is_named_by_its_pip_distribution():
    assert extras.message("p", "yaml").startswith("p: PyYAML (module yaml) is not installed")


@pytest.mark.parametrize("module", ["rclpy", "nav_msgs", "geometry_msgs", "rosgraph_msgs"])
def test_ros_modules_point_to_a_sourced_jazzy_or_the_ros_extra(module):
    line = extras.message("tire_node", module)
    assert "source ROS 2 Jazzy" in line and "pip install 'tire_model[ros]'" in line


def test_core_module_without_extra_and_a_hint():
    line = extras.message("tire-rig", "numba", hint="or pass --no-plot")
    assert "pip install numba" in line and "python3-numba" in line and "tire_model[" not in line
    assert line.endswith("; or pass --no-plot")
    assert extras.message("tire-rig", "notamodule_xyz") == \
        "tire-rig: notamodule_xyz is not installed: pip install notamodule_xyz"


def test_missing_and_require():
    assert extras.missing("math", "notamodule_xyz", "json", "no_such_pkg_q") == \
        ["notamodule_xyz", "no_such_pkg_q"]
    extras.require("p", "math", "json")
    with pytest.raises(extras.MissingDependency) as e:
        extras.require("p", "math", "no_such_pkg_q", "notamodule_xyz", hint="h")
    assert str(e.value) == extras.message("p", "no_such_pkg_q", "h")


def test_cli_guard_exit_2_only_for_optional_modules(capsys):
    def raising(exc):
        @extras.cli("tire-x")
        def main(argv=None):
            raise exc
        return main
    assert raising(extras.MissingDependency("tire-x: m is not installed"))([]) == 2
    assert capsys.readouterr().err.strip() == "tire-x: m is not installed"
    assert raising(ModuleNotFoundError("no", name="rosbags.rosbag2"))([]) == 2
    assert capsys.readouterr().err.strip() == extras.message("tire-x", "rosbags")
    assert raising(ModuleNotFoundError("no", name="nav_msgs.msg"))([]) == 2
    assert "source ROS 2 Jazzy" in capsys.readouterr().err
    with pytest.raises(ModuleNotFoundError):
        raising(ModuleNotFoundError("no", name="tire_model.nothing"))([])

    @extras.cli("tire-x")
    def ok(argv=None):
        return 0 if argv == ["a"] else 5
    assert ok(["a"]) == 0 and ok() == 5
