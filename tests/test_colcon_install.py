"""The colcon install of tire_model, used as ``ros2 run`` would use it (issue 12).

Runs when ``TIRE_INSTALL_PREFIX`` names the package's install prefix
(``<workspace>/install/tire_model``, with the workspace's ``install/setup.bash`` sourced):
``scripts/colcon_test.sh`` sets both and runs this suite through ``colcon test``. The rest of
the suite tests the source tree; this file tests what the install put where.
"""
import math
import os
import pathlib
import subprocess
import sys
import time

import pytest

PREFIX = os.environ.get("TIRE_INSTALL_PREFIX")
pytestmark = pytest.mark.skipif(
    not PREFIX, reason="no colcon install to test: TIRE_INSTALL_PREFIX unset "
    "(scripts/colcon_test.sh builds one and sets it)")

SCRIPTS = ("tire_node", "tire-eval", "tire-rig", "tire-bag", "tire-demo")


def prefix() -> pathlib.Path:
    return pathlib.Path(PREFIX).resolve()


def test_install_layout_is_what_ros2_run_and_ament_index_expect():
    p = prefix()
    for name in SCRIPTS:
        exe = p / "lib" / "tire_model" / name
        assert exe.is_file() and os.access(exe, os.X_OK), exe
    assert (p / "share" / "ament_index" / "resource_index" / "packages" / "tire_model").is_file()
    for name in ("package.xml", "config/car4.yaml", "config/default_car.tir"):
        assert (p / "share" / "tire_model" / name).is_file(), name
    assert str(p) in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep), (
        "source the workspace's install/setup.bash first")


def test_installed_python_package_and_shipped_files_come_from_the_install(tmp_path):
    """Outside the source tree, ``import tire_model`` and the shipped-file lookup must resolve
    to the install, not to a checkout or a pip install."""
    code = ("import tire_model, tire_model.cli.node, tire_model.ros.cdr\n"
            "from tire_model import tire_properties\n"
            "print(tire_model.__file__)\n"
            "print(tire_properties.shipped_file('car4.yaml'))\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60, check=True)
    module, config = res.stdout.split()
    assert pathlib.Path(module).resolve().is_relative_to(prefix()), module
    assert pathlib.Path(config).resolve() == prefix() / "share/tire_model/config/car4.yaml"


def test_installed_console_scripts_answer_help(tmp_path):
    for name in SCRIPTS:
        res = subprocess.run([str(prefix() / "lib" / "tire_model" / name), "--help"],
                             cwd=tmp_path, capture_output=True, text=True, timeout=60)
        assert res.returncode == 0 and "usage:" in res.stdout, (name, res.stderr)


def test_installed_tire_node_serves_a_wrench(tmp_path):
    """``ros2 run tire_model tire_node --ros-args --params-file <share>/config/car4.yaml``:
    the installed executable with the installed config answers a wheel state with a wrench."""
    from .ros_harness import RosTest
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from tire_model.kinematics import upright_wheel_state
    from tire_model.ros import cdr

    ros = RosTest()
    try:
        exe = prefix() / "lib" / "tire_model" / "tire_node"
        config = prefix() / "share" / "tire_model" / "config" / "car4.yaml"
        ros.proc = subprocess.Popen([str(exe), "--ros-args", "--params-file", str(config)],
                                    env=ros.env, cwd=tmp_path, stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        pub = ros.node.create_publisher(Odometry, "wheels/front_left/state", qos)
        got = []
        ros.node.create_subscription(WrenchStamped, "wheels/front_left/wrench", got.append, qos)
        # The install is a copy of the sources with its own numba cache: its first start
        # compiles the model (measured 97 s on the loaded 2-core machine, 4 s cached), so
        # the deadline covers a compile, not only discovery.
        ros.spin_until(lambda: pub.get_subscription_count() > 0
                       and ros.node.count_publishers("wheels/front_left/wrench") > 0,
                       300, "the installed tire_node (first start compiles the model)")
        alpha = math.radians(4.0)
        t0 = time.monotonic()

        def publish():
            t = time.monotonic() - t0
            state = upright_wheel_state(16.6, alpha, 0.0, 0.3165 - 0.018, 0.305, 16.6 * t, 0.8)
            stamp = ros.node.get_clock().now().nanoseconds
            pub.publish(deserialize_message(
                cdr.encode_odometry(stamp, "odom", "front_left", *state), Odometry))
            ros.executor.spin_once(timeout_sec=0.01)
            return bool(got) and abs(got[-1].wrench.force.y) > 500.0
        ros.spin_until(publish, 30, "a wrench with lateral force from the installed tire_node")
        w = got[-1].wrench
        assert all(math.isfinite(v) for v in (w.force.x, w.force.y, w.force.z, w.torque.z))
        assert got[-1].header.frame_id == "front_left"
    finally:
        ros.close()
