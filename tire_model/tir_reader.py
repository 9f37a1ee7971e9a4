"""Reader for TYDEX / MDI tyre property files (``.tir``).

The file is a sequence of ``[SECTION]`` headers, ``KEY = value`` lines and tables (rows of
numbers under a ``{col col}`` header, e.g. ``[SHAPE]``, ``[DEFLECTION_LOAD_CURVE]``).
``$`` starts a comment anywhere outside a quoted string, ``!`` starts a comment at the
start of a line. This module only turns text into :class:`TirFile`: it knows nothing of
the Magic Formula; :mod:`tire_model.tire_properties` decides what the keys mean.

Every error is a :class:`TirError` that names the file and, where there is one, the line
and the key: a broken file is never half-read silently.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field


class TirError(ValueError):
    """A ``.tir`` file cannot be used; the message names the file, line and key."""

    def __init__(self, path: str, message: str, line: int | None = None, key: str | None = None):
        where = str(path) + (f":{line}" if line is not None else "")
        what = f" key {key}:" if key else ""
        super().__init__(f"{where}:{what} {message}")
        self.path, self.line, self.key = str(path), line, key


@dataclass
class Entry:
    """One ``KEY = value`` line: the value is a float, or a str for quoted values."""

    key: str
    value: float | str
    section: str
    line: int


@dataclass
class TirFile:
    """The raw content of a ``.tir`` file, keys upper-cased, in file order."""

    path: str
    entries: dict[str, Entry] = field(default_factory=dict)
    units: dict[str, Entry] = field(default_factory=dict)   # the [UNITS] section
    tables: dict[str, list[tuple[float, ...]]] = field(default_factory=dict)
    sections: list[str] = field(default_factory=list)

    def get(self, key: str, default=None):
        e = self.entries.get(key)
        return default if e is None else e.value


# Tab, form feed, vertical tab and the DOS end-of-file mark are harmless in text files.
_ALLOWED_CONTROL = "\t\f\v\x1a"


def _strip_comment(text: str) -> str:
    """Remove a ``$`` comment that is not inside a quoted string."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "$":
            return text[:i]
    return text


def _parse_value(raw: str, path: str, lineno: int, key: str) -> float | str:
    raw = raw.strip()
    if not raw:
        raise TirError(path, "no value after '='", lineno, key)
    if raw[0] in "'\"":
        if len(raw) < 2 or raw[-1] != raw[0]:
            raise TirError(path, f"unterminated quoted string {raw!r}", lineno, key)
        return raw[1:-1].strip()
    try:
        value = float(raw)
    except ValueError:
        raise TirError(path, f"value {raw!r} is not a number", lineno, key) from None
    if value != value or value in (float("inf"), float("-inf")):
        raise TirError(path, f"value {raw!r} is not finite", lineno, key)
    return value


def parse_text(text: str, path: str = "<string>") -> TirFile:
    """Parse the text of a ``.tir`` file. Raises :class:`TirError`."""
    if text.startswith("\ufeff"):                   # a byte-order mark is not content
        text = text[1:]
    if not text.strip():
        raise TirError(path, "file is empty")
    for lineno, line in enumerate(text.splitlines(), start=1):
        if any(ord(c) < 32 and c not in _ALLOWED_CONTROL for c in line):
            raise TirError(path, "binary data (control characters): not a text property file",
                           lineno)
    tir = TirFile(path=str(path))
    section = ""
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip().strip("\x1a").strip()   # DOS end-of-file mark: no content
        if not stripped or stripped[0] in "!$":
            continue
        body = _strip_comment(stripped).strip()
        if not body:
            continue
        if body.startswith("["):
            if not body.endswith("]") or len(body) < 3:
                raise TirError(path, f"malformed section header {body!r}", lineno)
            section = body[1:-1].strip().upper()
            tir.sections.append(section)
            continue
        if body.startswith("{"):  # column header of a table
            tir.tables.setdefault(section, [])
            continue
        if "=" in body:
            key, _, raw = body.partition("=")
            key = key.strip().upper()
            if not key or not all(c.isalnum() or c == "_" for c in key):
                raise TirError(path, f"malformed key {key!r}", lineno)
            # [UNITS] is a namespace of its own: MASS there and MASS in [INERTIA] coexist.
            table = tir.units if section == "UNITS" else tir.entries
            if key in table:
                first = table[key]
                raise TirError(path, f"duplicate key (first defined at line {first.line})",
                               lineno, key)
            table[key] = Entry(key, _parse_value(raw, path, lineno, key), section, lineno)
            continue
        # A table row: numbers only, inside a section that holds a table.
        try:
            row = tuple(float(tok) for tok in body.split())
        except ValueError:
            raise TirError(path, f"cannot read line {body[:60]!r}: neither 'KEY = value', "
                                 "a [SECTION] nor a row of numbers", lineno) from None
        tir.tables.setdefault(section, []).append(row)
    if not tir.entries:
        raise TirError(path, "no 'KEY = value' entries: not a tyre property file")
    return tir


def read_tir(path: str | os.PathLike) -> TirFile:
    """Read and parse a ``.tir`` file from disk. Raises :class:`TirError`."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise TirError(path, f"cannot open: {exc.strerror}") from None
    if data.startswith(b"\xef\xbb\xbf"):   # UTF-8 byte-order mark (saved by some editors)
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:  # old files are often latin-1 (degree signs in comments)
        text = data.decode("latin-1")
    return parse_text(text, path)
