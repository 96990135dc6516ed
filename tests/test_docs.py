"""The README and docs/ say what is true: every ``lkbench`` command they show parses
with today's CLI (names, options, values), every lkbench import in their Python
examples exists, every relative link points at a file, and the README stays short.
The README's Python examples run (slow). The scenario format page's XML examples are
validated in tests/scenario/test_scenarios.py."""

from __future__ import annotations

import ast
import importlib
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from typer._click.exceptions import UsageError  # typer >= 0.29 vendors click
from typer.main import get_command

from lkbench.cli import app

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"```(\w*)\n(.*?)```", re.S)


def blocks(page: Path, languages: tuple[str, ...]) -> list[str]:
    return [code for lang, code in BLOCK.findall(page.read_text()) if lang in languages]


def commands(page: Path) -> list[list[str]]:
    """The ``lkbench`` command lines of a page's shell blocks, as argv (after
    ``lkbench``), without comments, pipes, redirections or what follows ``&&``."""
    found = []
    for code in blocks(page, ("", "bash", "sh", "console")):
        for line in code.splitlines():
            line = re.split(r"\s+#\s", line.strip(), maxsplit=1)[0]
            line = re.split(r"\s(?:&&|&|\||>|2>)(?:\s|$)", line)[0]
            if line.startswith("lkbench "):
                found.append(shlex.split(line)[1:])
    return found


def parse(argv: list[str]) -> None:
    """Parse argv as the CLI would, down to the last subcommand, running nothing."""
    command = get_command(app)
    ctx = command.make_context("lkbench", list(argv), resilient_parsing=False)
    while hasattr(command, "resolve_command") and ctx._protected_args + ctx.args:
        rest = ctx._protected_args + ctx.args
        name, command, rest = command.resolve_command(ctx, rest)
        ctx = command.make_context(name, rest, parent=ctx)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_command_shown_parses(page: Path) -> None:
    bad = []
    for argv in commands(page):
        if "--help" in argv or "--version" in argv:
            continue
        try:
            parse(argv)
        except UsageError as err:
            bad.append(f"lkbench {shlex.join(argv)}: {err.format_message()}")
    assert bad == []


def test_the_command_check_catches_a_stale_option() -> None:
    with pytest.raises(UsageError):
        parse(["bench", "--suite", "quick", "--no-such-option"])
    with pytest.raises(UsageError):
        parse(["bench", "--workers", "0"])
    with pytest.raises(UsageError):
        parse(["no-such-command"])


def lkbench_imports(code: str) -> list[tuple[str, str | None]]:
    """(module, name) of every lkbench import of a Python example."""
    found: list[tuple[str, str | None]] = []
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lkbench"):
            found += [(node.module or "", a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name.startswith("lkbench")]
    return found


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_lkbench_import_shown_exists(page: Path) -> None:
    missing = []
    for code in blocks(page, ("python",)):
        for module, name in lkbench_imports(code):
            try:
                imported = importlib.import_module(module)
            except ImportError as err:
                missing.append(f"{module}: {err}")
                continue
            if name is not None and not hasattr(imported, name):
                try:
                    importlib.import_module(f"{module}.{name}")
                except ImportError:
                    missing.append(f"{module}.{name}")
    assert missing == []


def test_public_names_of_the_facade_exist() -> None:
    import lkbench

    for name in lkbench.__all__:
        assert getattr(lkbench, name) is not None, name


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_relative_links_point_at_files(page: Path) -> None:
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text())
    broken = [link for link in links if "://" not in link and not (page.parent / link).exists()]
    assert broken == []


def test_readme_is_short() -> None:
    assert len((ROOT / "README.md").read_text().splitlines()) <= 300


#: Python examples that are not run, and why (their imports are checked above).
NOT_RUN = {
    "model.learn(": "trains SAC for 20,000 steps",
    "SCRClient(": "needs an lkbench scr-server running",
    "RecordVideo(": "a fragment (gym is imported in the example above it)",
}


def runnable_examples() -> list[tuple[str, str]]:
    examples = []
    for page in PAGES:
        for k, code in enumerate(blocks(page, ("python",))):
            if not any(marker in code for marker in NOT_RUN):
                examples.append((f"{page.name}-{k}", code))
    return examples


@pytest.mark.slow
@pytest.mark.parametrize(("name", "code"), runnable_examples(), ids=lambda v: str(v)[:30])
def test_python_examples_run(name: str, code: str, tmp_path: Path) -> None:
    script = tmp_path / f"{name}.py"
    script.write_text(code)
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=600, cwd=tmp_path
    )
    assert done.returncode == 0, f"{name}:\n{code}\n{done.stderr[-2000:]}"
