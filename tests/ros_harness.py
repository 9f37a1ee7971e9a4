"""Helpers to run tire_node as a subprocess and talk to it from a test (no launch)."""
import itertools
import os
import subprocess
import sys
import time

import pytest

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

# TIRE_TEST_DOMAIN_BASE keeps concurrent test runs on one machine apart (each its own range)
_domains = itertools.count(int(os.environ.get("TIRE_TEST_DOMAIN_BASE", 0))
                           or (os.getpid() % 40) * 5 + 1)


def ros_env(domain: int) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONUNBUFFERED="1")
    return env


class RosTest:
    """A node of the test's own, in its own context and domain, plus the node under test."""

    def __init__(self):
        self.domain = next(_domains) % 200 + 1
        self.env = ros_env(self.domain)
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = rclpy.create_node("tester", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.proc = None

    def start(self, *ros_args: str) -> subprocess.Popen:
        cmd = [sys.executable, "-m", "tire_model.ros.node", "--ros-args", *ros_args]
        self.proc = subprocess.Popen(cmd, env=self.env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        return self.proc

    def spin_until(self, cond, timeout: float, what: str):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
            if cond():
                return
            if self.proc is not None and self.proc.poll() is not None:
                raise AssertionError(f"tire_node exited ({self.proc.returncode}) while waiting "
                                     f"for {what}:\n{self.proc.stdout.read()}")
        log = ""
        if self.proc is not None:
            self.proc.terminate()
            log = self.proc.communicate(timeout=10)[0]
        raise AssertionError(f"timed out after {timeout} s waiting for {what}; node output:\n"
                             f"{log}")

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
