"""The README's tables that restate code are checked against the code, so they cannot drift:
the node's parameters, the flag bits, the slip array's fields, and the layout table."""
import pathlib
import re

from tire_model.node_config import GLOBAL, PER_WHEEL
from tire_model.tire_grid import SLIP_FIELDS
from tire_model.transient import TIRE_FLAGS

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def table_after(heading: str, first_col: str) -> list[list[str]]:
    """Rows (cells stripped) of the first table after ``heading`` whose header starts with
    ``first_col``."""
    text = README[README.index(heading):]
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"| {first_col} "))
    rows = []
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in re.split(r"(?<!\\)\|", ln)[1:-1]])
    return rows


def _value(cell: str, spec_default):
    cell = cell.strip("`")
    if isinstance(spec_default, bool):
        return cell == "true"
    if isinstance(spec_default, float):
        return float(cell)
    if isinstance(spec_default, tuple):
        return tuple(x.strip() for x in cell.strip("[]").split(","))
    return cell


def test_parameter_table_matches_the_specs():
    rows = table_after("### Parameters", "parameter")
    documented = {}
    for name, default, runtime, _ in rows:
        documented[name.strip("`")] = (default, runtime)
    expected = set(GLOBAL) | {f"<w>.{k}" for k in PER_WHEEL}
    assert set(documented) == expected
    for name, spec in GLOBAL.items():
        default, runtime = documented[name]
        assert _value(default, spec.default) == spec.default, name
        assert runtime.startswith("yes") == spec.runtime, name
    for key, spec in PER_WHEEL.items():
        default, runtime = documented[f"<w>.{key}"]
        assert runtime == "no" and not spec.runtime, key
        if isinstance(spec.default, float):
            assert float(default) == spec.default, key


def test_flag_table_matches_the_code():
    rows = table_after("MFResult.flags", "bit")
    assert {r[1].strip("`"): int(r[0]) for r in rows} == TIRE_FLAGS


def test_slip_fields_in_the_topic_table_match_the_code():
    row = next(r for r in table_after("### Topics", "topic") if "slip`" in r[0])
    listed = []
    for word in re.findall(r"`(\w+)`", row[4]):
        if word in SLIP_FIELDS and word not in listed:
            listed.append(word)
    assert listed == list(SLIP_FIELDS)
    assert f"{len(SLIP_FIELDS)} values" in row[4]


def test_layout_table_matches_the_tree():
    rows = table_after("## Layout", "path")
    named = set()
    for path_cell, _ in rows:
        parts = re.findall(r"`([^`]+)`", path_cell)
        base = pathlib.PurePosixPath(parts[0]).parent
        for i, part in enumerate(parts):
            named.add(part if i == 0 or "/" in part else str(base / part))
    modules = {str(p.relative_to(ROOT)) for p in (ROOT / "tire_model").rglob("*.py")
               if p.name != "__init__.py"}
    assert modules - named == set(), "modules missing from the README's layout table"
    missing = {n for n in named if n.startswith("tire_model/") and not (ROOT / n).exists()}
    assert missing == set(), "the layout table names files that do not exist"
