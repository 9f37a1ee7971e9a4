"""Install metadata against the code (issue 12): package.xml and setup.py declare what
tire_model/ imports (found by walking the AST), and every console script's ``--help`` and
missing-extra message work without the optional dependencies (hidden in a subprocess)."""
import ast
import pathlib
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from tire_model import extras

ROOT = pathlib.Path(__file__).resolve().parents[1]
# third-party module -> rosdep key (Python packages with a key in rosdistro's python.yaml)
ROSDEP_KEY = {"numpy": "python3-numpy", "numba": "python3-numba",
              "matplotlib": "python3-matplotlib", "yaml": "python3-yaml",
              "pytest": "python3-pytest"}
# no rosdep key: the README's colcon section has the pip step
PIP_ONLY = {"rosbags": "rosbags", "mcap": "mcap"}
# module -> the distribution setup.py names
PIP_DIST = {"numpy": "numpy", "numba": "numba", "matplotlib": "matplotlib", "yaml": "PyYAML",
            "rosbags": "rosbags", "mcap": "mcap"}
ROS_PACKAGE = re.compile(r"^(rclpy|rcl_interfaces|\w+_msgs|\w+_interfaces)$")


def third_party_imports(folder: str) -> dict[str, set[str]]:
    """{top-level module: files importing it} for the non-stdlib imports that are not this
    repository's own code (tire_model, tests, the examples/ a test imports)."""
    own = {"tire_model", "tests"} | {p.stem for p in (ROOT / "examples").glob("*.py")}
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top not in own:
                    found.setdefault(top, set()).add(str(path.relative_to(ROOT)))
    return found


def package_xml() -> dict[str, set[str]]:
    root = ET.parse(ROOT / "package.xml").getroot()
    out: dict[str, set[str]] = {}
    for el in root:
        if el.tag.endswith("depend"):
            out.setdefault(el.tag, set()).add(el.text.strip())
    return out


def key_of(module: str) -> str | None:
    if ROS_PACKAGE.match(module):
        return module
    return ROSDEP_KEY.get(module)


def setup_requirements() -> tuple[list[str], dict[str, list[str]]]:
    """install_requires and extras_require of setup.py, read from its AST."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    kw = {k.arg: k.value for n in ast.walk(tree) if isinstance(n, ast.Call)
          for k in n.keywords if k.arg in ("install_requires", "extras_require")}
    return ast.literal_eval(kw["install_requires"]), ast.literal_eval(kw["extras_require"])


def dist(req: str) -> str:
    return re.split(r"[\[<>=!~ ;]", req, maxsplit=1)[0].lower()


def test_package_xml_declares_every_import():
    deps = package_xml()
    run = deps.get("exec_depend", set()) | deps.get("depend", set())
    problems = []
    for module, files in sorted(third_party_imports("tire_model").items()):
        if module in PIP_ONLY:
            continue                                   # checked in the README test below
        key = key_of(module)
        if key is None:
            problems.append(f"{module} (imported by {', '.join(sorted(files))}): no rosdep key "
                            "known; add it to package.xml and ROSDEP_KEY, or to PIP_ONLY and "
                            "the README's pip step")
        elif key not in run:
            problems.append(f"{module} (imported by {', '.join(sorted(files))}): "
                            f"<exec_depend>{key}</exec_depend> missing from package.xml")
    assert not problems, "\n".join(problems)


def test_package_xml_declares_nothing_unused():
    deps = package_xml()
    used = {key_of(m) for m in third_party_imports("tire_model")}
    test_used = {key_of(m) for m in third_party_imports("tests")}
    unused = sorted(deps.get("exec_depend", set()) - used)
    assert not unused, f"package.xml declares {unused}, which tire_model/ does not import"
    stale = sorted(deps.get("test_depend", set()) - test_used)
    assert not stale, f"package.xml test_depend {stale} is not imported by tests/"


def test_tests_imports_are_declared():
    deps = package_xml()
    declared = set().union(*deps.values())
    missing = sorted(f"{m} -> {key_of(m)}" for m in third_party_imports("tests")
                     if m not in PIP_ONLY and key_of(m) not in declared)
    assert not missing, f"tests/ import {missing}: add test_depend (or exec_depend) entries"


def test_pip_only_modules_have_the_readme_pip_step():
    readme = (ROOT / "README.md").read_text()
    pip_lines = [line for line in readme.splitlines() if re.search(r"pip3? install", line)]
    for module in third_party_imports("tire_model"):
        if module in PIP_ONLY:
            assert any(PIP_ONLY[module] in line for line in pip_lines), (
                f"{module} has no rosdep key: the README needs a 'pip install "
                f"{PIP_ONLY[module]}' step for colcon users")


def test_setup_py_declares_every_python_import():
    core, extra = setup_requirements()
    core = {dist(r) for r in core}
    for module in ("numpy", "numba"):
        assert PIP_DIST[module].lower() in core, f"{module} missing from install_requires"
    for module in third_party_imports("tire_model"):
        if module in extras.OPTIONAL and extras.OPTIONAL[module][0]:
            name = extras.OPTIONAL[module][0]
            assert name in extra, f"extra '{name}' (for {module}) missing from setup.py"
            assert PIP_DIST[module].lower() in {dist(r) for r in extra[name]}, (
                f"setup.py extra '{name}' lacks {PIP_DIST[module]} (for {module})")
        elif module not in ("numpy", "numba") and not ROS_PACKAGE.match(module):
            pytest.fail(f"{module} is imported but neither a core dependency nor in "
                        "tire_model.extras.OPTIONAL")
    assert {dist(r) for r in extra["test"]} >= {"pytest"}


def test_requirements_txt_covers_the_extras():
    """scripts/setup.sh installs requirements.txt: everything setup.py's extras name."""
    reqs = {dist(line) for line in (ROOT / "requirements.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")}
    core, extra = setup_requirements()
    wanted = {dist(r) for r in core + [r for rs in extra.values() for r in rs]} - {
        "setuptools", "pytest"}
    assert wanted <= reqs | {"pytest"}, f"requirements.txt lacks {sorted(wanted - reqs)}"


# --- console scripts without the optional dependencies ----------------------------------

HIDE = ("matplotlib", "rosbags", "yaml", "mcap", "rclpy")
SCRIPTS = {"tire-eval": "tire_model.cli.evaluate", "tire-rig": "tire_model.cli.rig",
           "tire_node": "tire_model.cli.node", "tire-demo": "tire_model.ros.demo",
           "tire-bag": "tire_model.cli.bag"}


def run_hidden(module: str, argv: list[str], hide=HIDE, cwd=None):
    """Run ``module.main(argv)`` in a Python where the ``hide`` modules cannot be imported."""
    code = ("import sys\n"
            f"for m in {list(hide)!r}:\n"
            "    sys.modules[m] = None\n"
            f"from {module} import main\n"
            f"rc = main({argv!r})\n"
            "assert 'rclpy' not in sys.modules or sys.modules['rclpy'] is None\n"
            "sys.exit(rc)\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, cwd=cwd or ROOT)


def test_console_scripts_are_the_ones_tested():
    text = (ROOT / "setup.py").read_text()
    entries = dict(re.findall(r'"([\w-]+) = ([\w.]+):main"', text))
    assert entries == SCRIPTS


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_help_works_without_optional_dependencies(script):
    argv = ["tire_node", "--help"] if script == "tire_node" else ["--help"]
    res = run_hidden(SCRIPTS[script], argv)
    assert res.returncode == 0, res.stderr
    assert "usage:" in res.stdout and "Traceback" not in res.stderr


def test_tire_node_help_lists_every_parameter():
    from tire_model import node_config
    res = run_hidden(SCRIPTS["tire_node"], ["tire_node", "-h", "--ros-args", "-p", "x:=1"])
    assert res.returncode == 0, res.stderr
    for name in node_config.GLOBAL:
        assert re.search(rf"^  {name}\b", res.stdout, re.M), name
    for name in node_config.PER_WHEEL:
        assert f"<wheel>.{name}" in res.stdout


CASES = [  # script, argv, hidden module, extra named in the message
    ("tire-rig", ["lateral", "--out", "{tmp}"], ("matplotlib",), "plot"),
    ("tire-bag", ["replay", "in", "--out", "{tmp}/o"], ("yaml",), "bags"),
    ("tire-bag", ["replay", "in", "--out", "{tmp}/o"], ("rosbags",), "bags"),
    ("tire-bag", ["compare", "a", "b"], ("rosbags",), "bags"),
    ("tire-bag", ["compare", "a", "b", "--plot", "x.png"], ("matplotlib",), "plot"),
    ("tire-bag", ["check", "a"], ("rosbags",), "bags"),
    ("tire-bag", ["record", "{tmp}/r"], ("rclpy",), "ros"),
    ("tire-bag", ["play", "a"], ("rclpy",), "ros"),
    ("tire_node", ["tire_node"], ("rclpy",), "ros"),
    ("tire-demo", ["--out", "{tmp}"], ("rclpy",), "ros"),
    ("tire-demo", ["--out", "{tmp}"], ("matplotlib",), "plot"),
]


@pytest.mark.parametrize("script,argv,hide,extra", CASES,
                         ids=[f"{c[0]}-{c[1][0]}-{c[2][0]}" for c in CASES])
def test_missing_extra_is_one_line_and_exit_2(tmp_path, script, argv, hide, extra):
    argv = [a.format(tmp=tmp_path) for a in argv]
    res = run_hidden(SCRIPTS[script], argv, hide=hide, cwd=tmp_path)
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(script) and f"tire_model[{extra}]" in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == [], "the command wrote output before failing"


def test_tire_rig_no_plot_needs_no_matplotlib(tmp_path):
    res = run_hidden(SCRIPTS["tire-rig"], ["step_steer", "--out", str(tmp_path), "--no-plot"],
                     hide=("matplotlib",))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "step_steer.csv").exists()
