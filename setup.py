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
    # ROS 2 packages (rclpy, message packages) come from the ROS install or the
    # ros-jazzy-* wheels in requirements.txt, never from here.
    install_requires=["setuptools", "numpy"],
    zip_safe=True,
    maintainer="tire_model developers",
    maintainer_email="tire_model@example.com",
    description="Transient Magic Formula tire-force node for ROS 2",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "tire-eval = tire_model.cli.evaluate:main",
            "tire-rig = tire_model.cli.rig:main",
            "tire_node = tire_model.ros.node:main",
            "tire-demo = tire_model.ros.demo:main",
            "tire-bag = tire_model.cli.bag:main",
        ],
    },
)
