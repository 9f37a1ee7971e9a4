"""ament_python package: colcon builds it in a ROS 2 workspace; pip installs it in a venv."""
from glob import glob

from setuptools import find_packages, setup

package_name = "tire_model"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["tests", "bench"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*")),
    ],
    # The core (tire-eval, tire-rig --no-plot, tire_model.* without ros/): numpy for the
    # equations, numba for the compiled model. README "Dependencies" says why each is there.
    install_requires=["setuptools", "numpy", "numba"],
    extras_require={
        "plot": ["matplotlib"],                  # tire-rig/tire-demo figures, compare --plot
        "bags": ["rosbags", "PyYAML"],           # tire-bag; PyYAML reads the node YAML
        # rclpy and the messages, for a venv without a sourced ROS 2 Jazzy (colcon users
        # get them from ROS through package.xml instead)
        "ros": ["ros-jazzy-rclpy[fastrtps]", "ros-jazzy-common-interfaces"],
        "test": ["pytest"],
    },
    zip_safe=True,
    maintainer="tire_model developers",
    maintainer_email="tire_model@example.com",
    description="Transient Magic Formula tire-force node for ROS 2",
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "tire-eval = tire_model.cli.evaluate:main",
            "tire-rig = tire_model.cli.rig:main",
            "tire_node = tire_model.cli.node:main",
            "tire-demo = tire_model.ros.demo:main",
            "tire-bag = tire_model.cli.bag:main",
        ],
    },
)
