"""``tire_node`` console script: ``--help`` lists the node's parameters without starting ROS;
anything else starts :func:`tire_model.ros.node.main` with the ROS arguments.

    tire_node [--ros-args --params-file FILE -p NAME:=VALUE -r FROM:=TO ...]
"""
from __future__ import annotations

import sys

from .. import extras, node_config

USAGE = "usage: tire_node [-h] [--ros-args [--params-file FILE] [-p NAME:=VALUE] ...]"


def _rule(default, rule) -> str:
    if isinstance(rule, tuple) and rule and isinstance(rule[0], str):
        return "one of " + "|".join(rule)
    if isinstance(rule, tuple):
        return f"in [{rule[0]:g}, {rule[1]:g}]"
    return ""


def _yaml(value) -> str:
    return str(value).lower() if isinstance(value, bool) else repr(value)


def _type(default) -> str:
    return {bool: "bool", float: "double", str: "string", list: "string[]"}.get(
        type(default), "string")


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
    for name, (default, text, rule, runtime) in node_config.GLOBAL.items():
        extra = ", ".join(x for x in (f"default {_yaml(default)}", _rule(default, rule)) if x)
        lines.append(f"  {name}{' *' if runtime else ''} ({_type(default)}, {extra}): {text}")
    lines.append("per wheel, as <wheel>.<name> (e.g. front_left.tir):")
    for name, (default, text) in node_config.PER_WHEEL.items():
        shown = "" if default is None else f", default {_yaml(default)}"
        lines.append(f"  <wheel>.{name} ({_type(default) if default is not None else 'string'}"
                     f"{shown}): {text}")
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
