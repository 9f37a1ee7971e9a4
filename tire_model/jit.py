"""The compiler of the equations: numba, with an on-disk cache that works in any install.

Every equation module decorates its functions with :func:`njit` from here, so that

- the code is compiled to machine code once per machine and loaded from the cache after
  (``cache=True``); no ``fastmath``: IEEE arithmetic, the same numbers as plain Python;
- ``NUMBA_DISABLE_JIT=1`` runs the very same source as plain Python (for pdb, coverage,
  tracebacks);
- the cache goes to ``NUMBA_CACHE_DIR`` when set, else next to the sources when that
  directory is writable, else to ``$XDG_CACHE_HOME/tire_model/numba`` (default
  ``~/.cache/tire_model/numba``): a read-only install tree (a colcon ``install/`` owned by
  another user) still caches.
"""
from __future__ import annotations

import os
import tempfile

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
ENV_CACHE_DIR = "NUMBA_CACHE_DIR"


def user_cache_dir() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "tire_model", "numba")


def _writable(path: str) -> bool:
    """Whether files can be created in ``path`` (tried, as root ignores mode bits)."""
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            return True
    except OSError:
        return False


def cache_dir(package_dir: str = PACKAGE_DIR) -> str | None:
    """Where the compiled code is cached; None: numba's default, next to the sources."""
    if os.environ.get(ENV_CACHE_DIR):
        return os.environ[ENV_CACHE_DIR]
    if _writable(os.path.join(package_dir, "__pycache__")):
        return None
    return user_cache_dir()


CACHE_DIR = cache_dir()
if CACHE_DIR is not None:
    os.environ.setdefault(ENV_CACHE_DIR, CACHE_DIR)

import numba  # noqa: E402  (after NUMBA_CACHE_DIR is decided)

if CACHE_DIR is not None:
    numba.config.CACHE_DIR = CACHE_DIR    # numba imported earlier by someone else
DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")
prange = numba.prange


def njit(fn=None, **options):
    """``numba.njit`` with the project's options: cached, numpy error model (a division
    by zero gives inf/nan as in numpy instead of raising), never fastmath."""
    options = {"cache": True, "error_model": "numpy", **options}
    if fn is None:
        return lambda f: numba.njit(f, **options)
    return numba.njit(fn, **options)
