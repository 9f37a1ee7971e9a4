"""``tire_node`` console script: ``--help`` lists the node's parameters without starting ROS;
anything else starts :func:`tire_model.ros.node.main` with the ROS arguments.

    tire_node [--ros-args --params-file FILE -p NAME:=VALUE -r FROM:=TO ...]
"""
from __future__ import annotations

import sys

from .. import extras, node_config

USAGE = "usage: tire_node [-h] [--ros-args [--params-file FILE] [-p NAME:=VALUE] ...]"


def _yaml(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, tuple):
        return "[" + ", ".join(value) + "]"
    return repr(value)


def _describe(spec: node_config.ParamSpec) -> str:
    kind = {bool: "bool", float: "double", str: "string", tuple: "string[]"}.get(
        type(spec.default), "string")
    parts = [kind, f"default {_yaml(spec.default)}"]
    if spec.range:
        parts.append(f"in [{spec.range[0]:g}, {spec.range[1]:g}]")
    if spec.choices:
        parts.append("one of " + "|".join(c or "''" for c in spec.choices))
    return f"({', '.join(parts)}): {spec.description}"


def help_text() -> str:
    lines = [USAGE, "",
             "Serve Magic Formula tyre wrenches for N wheels on a fixed-rate timer (README "
             "\"ROS 2 node\").",
             "Subscribes wheels/<w>/state (nav_msgs/Odometry; wheels/<w>/load with "
             "load_source topic),",
             "publishes wheels/<w>/wrench, contact_wrench (geometry_msgs/WrenchStamped), "
             "slip (std_msgs/Float64MultiArray), /diagnostics.",
             "", "options:", "  -h, --help  show this help and exit (ROS is not started)",
             "", "parameters (set with --ros-args -p NAME:=VALUE or --params-file FILE; "
             "* = settable at run time):"]
    for name, spec in node_config.GLOBAL.items():
        lines.append(f"  {name}{' *' if spec.runtime else ''} {_describe(spec)}")
    lines.append("per wheel, as <wheel>.<name> (e.g. front_left.tir):")
    for name, spec in node_config.PER_WHEEL.items():
        lines.append(f"  <wheel>.{name}{' *' if spec.runtime else ''} {_describe(spec)}")
    lines += ["", "shipped config: share/tire_model/config/car4.yaml (colcon install), or "
              "car4.yaml by name for tire-bag replay."]
    return "\n".join(lines)


@extras.cli("tire_node")
def main(argv: list[str] | None = None) -> int:
    args = sys.argv if argv is None else argv
    ours = args[1:args.index("--ros-args")] if "--ros-args" in args else args[1:]
    if "-h" in ours or "--help" in ours:
        print(help_text())
        return 0
    extras.require("tire_node", "rclpy")
    from ..ros import node
    return node.main(argv)


if __name__ == "__main__":
    sys.exit(main())
