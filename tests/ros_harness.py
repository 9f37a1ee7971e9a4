"""Helpers to run tire_node as a subprocess and talk to it from a test (no launch)."""
import contextlib
import fcntl
import itertools
import os
import subprocess
import sys
import tempfile
import time

import pytest

rclpy = pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

_LOCKS = os.path.join(tempfile.gettempdir(), "tire_model_ros_domains")
_held: dict[int, int] = {}    # domain -> descriptor of its lock, held by this process


def _claim(domain: int) -> bool:
    """Lock ``domain`` for this process and the nodes it starts (they inherit the lock), or
    False when another test run on this machine holds it."""
    os.makedirs(_LOCKS, exist_ok=True)
    fd = os.open(os.path.join(_LOCKS, f"{domain}.lock"), os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return False
    _held[domain] = fd
    return True


def _free_domains(base: int):
    """Counter values n from ``base`` whose domain n % 200 + 1 this process has claimed.

    Concurrent test runs whose ranges overlap (a run takes more than 20 domains, and a base
    of 0 picks one from the pid) used to share a domain: a test then read another run's
    tire_node (friction_scale 1.0 or 0.9 where its own node had 0.8). A domain is now used
    by one run at a time; a node left running by a killed run keeps its domain locked."""
    for n in itertools.count(base):
        if _claim(n % 200 + 1):
            yield n


# TIRE_TEST_DOMAIN_BASE keeps concurrent test runs on one machine apart (each its own range);
# callers take ``next(_domains) % 200 + 1``
_domains = _free_domains(int(os.environ.get("TIRE_TEST_DOMAIN_BASE", 0))
                         or (os.getpid() % 40) * 5 + 1)


def held_fds(env: dict) -> tuple:
    """``pass_fds`` for a ROS process started in ``env`` (:func:`ros_env`): the lock of its
    domain, so that a process left running by a killed test run keeps its domain locked, as
    the nodes RosTest.start starts do."""
    return (_held[int(env["ROS_DOMAIN_ID"])],)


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
                                     stderr=subprocess.STDOUT, text=True,
                                     pass_fds=(_held[self.domain],))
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


class _WrenchStamps:
    """A stand-in for a node's output publisher: keeps the stamp of each wrench published."""

    def __init__(self, kind: str, out: list):
        self.kind, self.out = kind, out

    def publish(self, raw) -> None:
        if self.kind == "wrench":
            from tire_model.ros import cdr
            self.out.append(cdr.decode_wrench_stamped(raw)[0])


def wrench_stamp_publishers(wheel: str, out: list) -> dict:
    """``TireNode.pub`` for an in-process node that is never spun: the stamps [ns] of
    ``wheel``'s wrench outputs go to ``out``, the other kinds nowhere."""
    return {wheel: {k: _WrenchStamps(k, out) for k in ("wrench", "contact_wrench", "slip")}}


@contextlib.contextmanager
def in_process_node(namespace: str, **params):
    """A TireNode in this process, never spun (a test calls its callbacks), on a context of
    its own in the test domain base; ``params`` are its parameter overrides."""
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from tire_model.ros.node import TireNode
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get("TIRE_TEST_DOMAIN_BASE", 0)))
    node = TireNode(context=ctx, namespace=f"/{namespace}_{os.getpid()}", parameter_overrides=[
        Parameter(k, value=v) for k, v in params.items()])
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
