"""The package layout keeps ROS at its edge (DEVELOPERS: architecture; README "Layout").

Walks ``tire_model/``: only modules in ``tire_model/ros/`` may import rclpy or a ROS message
package, and every other module imports without loading rclpy.
"""
import ast
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "tire_model"
# rclpy and the packages of ROS interfaces (they pull in rclpy's type support)
ROS_IMPORT = re.compile(r"^(rclpy|rcl_interfaces|rosidl_\w+|\w+_msgs|\w+_interfaces)(\.|$)")


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        yield path, ".".join(rel.parts).removesuffix(".__init__")


def _imports(path):
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module


def test_only_the_ros_subpackage_imports_ros():
    offenders = [f"{name} imports {imp}" for path, name in _modules()
                 if not name.startswith("tire_model.ros")
                 for imp in _imports(path) if ROS_IMPORT.match(imp)]
    assert not offenders, offenders


def test_everything_outside_ros_imports_without_rclpy():
    names = [name for _, name in _modules() if not name.startswith("tire_model.ros")]
    names += ["tire_model.ros.cdr", "tire_model.ros.messages",
              "tire_model.ros.bag_files"]   # rclpy-free by design
    code = ("import importlib, sys\n"
            f"for n in {names!r}:\n"
            "    importlib.import_module(n)\n"
            "    assert 'rclpy' not in sys.modules, n + ' loaded rclpy'\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=ROOT)


def test_console_scripts_point_at_functions():
    setup = (ROOT / "setup.py").read_text()
    entries = re.findall(r'"([\w-]+) = ([\w.]+):(\w+)"', setup)
    assert {e[0] for e in entries} >= {"tire-eval", "tire-rig", "tire_node", "tire-demo",
                                       "tire-bag"}
    for _, module, func in entries:
        src = (ROOT / (module.replace(".", "/") + ".py")).read_text()
        assert re.search(rf"^def {func}\(", src, re.M), f"{module}:{func} not defined"
