"""The layers of docs/architecture.md hold: no import circle, no upward import, the
diagram drawn from the imports as they are, and CLI modules that only parse and print."""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import layers  # noqa: E402


@pytest.fixture(scope="module")
def edges() -> dict[str, set[str]]:
    return layers.graph()


def test_every_package_has_a_layer(edges) -> None:
    code_packages = {p.parent.name for p in layers.PACKAGE.glob("*/__init__.py")}
    data_only = {"hyperparams", "suites", "schemas"}  # YAML and JSON files, no code
    assert code_packages - data_only - {"scenarios"} == set(layers.LAYERS)


def test_no_import_circle(edges) -> None:
    assert layers.circles(edges) == []


def test_no_upward_import(edges) -> None:
    assert layers.upward_imports(edges) == []


def test_the_checks_catch_what_they_are_for() -> None:
    """The two checks fail on a made-up graph with a circle and an upward import."""
    fake = {
        "lkbench.world.track": {"lkbench.task.env"},
        "lkbench.task.env": {"lkbench.world.track"},
    }
    assert layers.upward_imports(fake) == ["lkbench.world.track -> lkbench.task.env"]
    assert layers.circles(fake) == [["lkbench.task.env", "lkbench.world.track"]]


def test_architecture_page_shows_the_layers_as_they_are(edges) -> None:
    page = (ROOT / "docs" / "architecture.md").read_text()
    block = re.search(r"```mermaid\n.*?```", page, re.S)
    assert block is not None, "docs/architecture.md has no mermaid diagram"
    assert block.group(0) == layers.mermaid(edges), (
        "docs/architecture.md's diagram is not the imports' (regenerate it: python tools/layers.py)"
    )


#: What a CLI module may loop over: the library's answers it prints (rows, lines,
#: problems...), column names; never cells, files or episodes (the library's work).
PRINTED = re.compile(
    r"^(rows|lines|problems|results|results_of|written|verdicts|[A-Z_]+(\[.*\])?)$"
)


def _printing_loop(iterable: ast.expr) -> bool:
    if isinstance(iterable, ast.Tuple | ast.List):
        return all(isinstance(e, ast.Constant) for e in iterable.elts)
    return bool(PRINTED.match(ast.unparse(iterable)))


def test_cli_modules_only_parse_and_print() -> None:
    offenders = []
    for path in sorted((layers.PACKAGE / "cli").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.For | ast.comprehension) and not _printing_loop(node.iter):
                offenders.append(f"{path.name}: loops over {ast.unparse(node.iter)}")
        assert not [n for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.While)]
    assert offenders == []


def test_the_cli_check_catches_a_loop_over_cells() -> None:
    tree = ast.parse("for cell in expand(suite):\n    run(cell)")
    loop = next(n for n in ast.walk(tree) if isinstance(n, ast.For))
    assert not _printing_loop(loop.iter)


def test_the_old_flat_module_paths_still_import_with_a_warning():
    import lkbench.task.env
    from lkbench._moved import MOVED

    with pytest.warns(DeprecationWarning, match="moved to lkbench.task.env"):
        import lkbench.env
    assert sys.modules["lkbench.env"] is lkbench.task.env
    assert set(MOVED.values()) <= set(layers.graph())  # every target exists
