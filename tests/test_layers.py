"""Package structure: the import graph has no upward arrow, moved modules keep their old
path as a deprecated alias, and modules and functions stay small (docs/design.md).

Sizes: no module over 500 lines and no function over 60 body lines (the statements after
the docstring), except the ones in the allow-lists below, each with the reason.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "bondlab"

#: Lower layers and the layers above them that they must not import.
LOWER = ("vision", "energy", "sim")
UPPER = ("report", "compare", "batch", "cli", "demo")

MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 60

#: Modules over 500 lines, and why they are not split (yet).
LONG_MODULES = {
    "params.py": "the scene schema: one dataclass per section with its checks",
}

#: Functions over 60 body lines (module: function), and why.
LONG_FUNCTIONS: dict[str, str] = {}


def _modules():
    return sorted(PACKAGE.rglob("*.py"))


def _rel(path: Path) -> str:
    return path.relative_to(PACKAGE).as_posix()


def _imported(path: Path) -> set[str]:
    """Absolute names of the bondlab modules ``path`` imports (anywhere in the file)."""
    package = ["bondlab", *path.relative_to(PACKAGE).parent.parts]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *([node.module] if node.module else [])])
            names.add(module)
            names |= {f"{module}.{a.name}" for a in node.names}
    return {n for n in names if n == "bondlab" or n.startswith("bondlab.")}


def _layer_of(name: str) -> str | None:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else None


def test_imports_are_parsed():
    # the parser sees absolute, relative and function-level imports
    found = _imported(PACKAGE / "cli" / "campaign.py")
    assert "bondlab.errors" in found and "bondlab.demo" in found


@pytest.mark.parametrize("layer", LOWER)
def test_no_upward_import(layer):
    arrows = sorted(
        f"{_rel(p)} → {name}"
        for p in (PACKAGE / layer).rglob("*.py")
        for name in _imported(p) if _layer_of(name) in UPPER
    )
    assert arrows == []


def test_module_sizes():
    long = {_rel(p): n for p in _modules()
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES}
    assert sorted(set(long) - set(LONG_MODULES)) == []
    assert sorted(set(LONG_MODULES) - set(long)) == []  # an entry no longer needed goes


def _body_lines(node) -> int:
    body = node.body
    if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        body = body[1:]
    return body[-1].end_lineno - body[0].lineno + 1 if body else 0


def test_function_sizes():
    long = sorted(
        f"{_rel(p)}:{node.name}"
        for p in _modules()
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        and _body_lines(node) > MAX_FUNCTION_LINES
    )
    assert sorted(set(long) - set(LONG_FUNCTIONS)) == []
    assert sorted(set(LONG_FUNCTIONS) - set(long)) == []


def test_allow_lists_name_existing_files():
    names = {_rel(p) for p in _modules()}
    stale = [k for k in [*LONG_MODULES, *(f.split(":")[0] for f in LONG_FUNCTIONS)]
             if k not in names]
    assert stale == []


@pytest.mark.parametrize(("old", "new", "name"), [
    ("bondlab.report.demo", "bondlab.demo", "run_demo"),
    ("bondlab.compare.campaign", "bondlab.synth.campaign", "render_campaign"),
])
def test_moved_module_is_a_deprecated_alias(old, new, name):
    shim = importlib.import_module(old)  # importing the old path does not warn
    with pytest.warns(DeprecationWarning, match=new):
        value = getattr(shim, name)
    assert value is getattr(importlib.import_module(new), name)
    with pytest.raises(AttributeError):
        shim._private  # noqa: B018


def test_one_name_per_meaning_and_the_old_simulation_names_warn():
    """The gap's contact line and the IR profile's front had one name, and so had a run's
    outcome and a measured velocity's status: the simulator's are renamed (issue 16 §4)."""
    import bondlab.sim.fronts as fronts
    import bondlab.sim.result as result
    import bondlab.vision as vision

    assert fronts.gap_front is not vision.front_position
    assert result.RUN_STATUSES != vision.STATUSES
    with pytest.warns(DeprecationWarning, match="use gap_front"):
        assert fronts.front_position is fronts.gap_front
    with pytest.warns(DeprecationWarning, match="use RUN_STATUSES"):
        assert result.STATUSES is result.RUN_STATUSES
