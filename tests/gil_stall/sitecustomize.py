"""Fault injection for live tests: put this folder on a process's PYTHONPATH and set
``TIRE_GIL_STALL_FILE``; when that file appears, a thread holds the GIL for the seconds the
file says, then writes ``<file>.done``. The process's middleware threads keep receiving and
acknowledging, its Python (executor, callbacks, timers) stands still: what a loaded machine, a
garbage collection or a long first tick does to a node."""
import os
import sys
import threading
import time

_TRIGGER = os.environ.get("TIRE_GIL_STALL_FILE")


def _stall() -> None:
    while not os.path.exists(_TRIGGER):
        time.sleep(0.01)
    with open(_TRIGGER) as fh:
        seconds = float(fh.read() or "0.5")
    old = sys.getswitchinterval()
    sys.setswitchinterval(seconds + 1.0)    # no other thread gets the GIL meanwhile
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass
    sys.setswitchinterval(old)
    with open(_TRIGGER + ".done", "w") as fh:
        fh.write(f"held the GIL for {seconds:g} s\n")


if _TRIGGER:
    threading.Thread(target=_stall, daemon=True).start()
