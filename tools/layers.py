"""lkbench's import graph and its layers, read from the source (ast, nothing imported).

``python tools/layers.py`` prints the Mermaid diagram that ``docs/architecture.md``
embeds; ``tests/test_architecture.py`` fails when the diagram and the imports differ,
when a module imports from a layer above its own, or when imports form a circle.
Every import counts: at module level, inside functions (lazy) and under
``TYPE_CHECKING``, because each is a dependency a reader has to know about.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "lkbench"

#: Each package's layer, lowest first. A module may import from its own package and
#: from packages of a lower layer only; packages of one layer do not import each other.
#: The top (the ``lkbench`` facade, ``__main__``, ``testing``) may import anything.
LAYERS: dict[str, int] = {
    "core": 0,
    "world": 1,
    "backends": 2,
    "scenario": 3,
    "task": 4,
    "agents": 5,
    "fast": 6,
    "run": 7,
    "scr": 7,
    "bench": 8,
    "report": 9,
    "cli": 10,
}
TOP = 11
#: What each layer holds, for the diagram.
ROLES: dict[str, str] = {
    "core": "errors, strict JSON, name lookups, input paths, safe XML, version, source digest",
    "world": "segments, Track, rays, vehicle dynamics, scenario spec",
    "backends": "highway-env and SUMO (every simulator import)",
    "scenario": "XML read/write, XSD, checks of meaning, bundled scenarios",
    "task": "SCR sensors, feature sets, rewards, termination, metrics, env, render",
    "agents": "Q-learning, SB3 agents, tiles, hyperparameters, scripted drivers",
    "fast": "the compiled, batched fast path: envs, episode metrics, batched learners",
    "run": "train (one run, a batch), evaluation, curve, checkpoints, run directory, provenance",
    "scr": "SCR protocol, UDP server, client",
    "bench": "suites, cells, executors, runner, records read as runs, verify",
    "report": "statistics, leaderboards, claims, path comparison, figures, web page, publish",
    "cli": "one thin module per command group",
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    base = base[: len(base) - node.level + (1 if _is_package(module) else 0)]
    return ".".join([*base, node.module] if node.module else base)


def _is_package(module: str) -> bool:
    return (PACKAGE.parent / Path(*module.split(".")) / "__init__.py").is_file()


def imports_of(path: Path) -> set[str]:
    """The lkbench modules ``path`` imports (``from lkbench.x import y`` counts as
    ``lkbench.x.y`` when that is a module, else ``lkbench.x``)."""
    module = module_name(path)
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "lkbench")
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            if target.split(".")[0] != "lkbench":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                is_module = (PACKAGE.parent / Path(*sub.split("."))).with_suffix(".py").is_file()
                found.add(sub if is_module or _is_package(sub) else target)
    found.discard(module)
    return found


def graph() -> dict[str, set[str]]:
    """Module -> the lkbench modules it imports, for every module of the package."""
    return {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def package_of(module: str) -> str:
    """``lkbench.task.env`` -> ``task``; modules of the top (``lkbench``,
    ``lkbench.testing``) -> ``lkbench``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and parts[1] in LAYERS) else "lkbench"


def layer_of(module: str) -> int:
    return LAYERS.get(package_of(module), TOP)


def upward_imports(edges: dict[str, set[str]]) -> list[str]:
    """Every import of a module from a package of its own layer or above (not its own
    package), as ``importer -> imported``."""
    bad = []
    for source, targets in sorted(edges.items()):
        for target in sorted(targets):
            same = package_of(source) == package_of(target)
            if not same and layer_of(target) >= layer_of(source):
                bad.append(f"{source} -> {target}")
    return bad


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The import circles (strongly connected components of more than one module, or a
    module that imports itself), each as its sorted modules (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def package_edges(edges: dict[str, set[str]]) -> dict[str, set[str]]:
    """Package -> the packages it imports from (its own excluded)."""
    out: dict[str, set[str]] = defaultdict(set)
    for source, targets in edges.items():
        for target in targets:
            if package_of(source) != package_of(target):
                out[package_of(source)].add(package_of(target))
    return out


def mermaid(edges: dict[str, set[str]]) -> str:
    """The layers as a Mermaid flowchart, top layer first: one node per package (its
    role and modules), one arrow per package dependency."""
    modules: dict[str, list[str]] = defaultdict(list)
    for module in edges:
        package = package_of(module)
        if package in LAYERS:
            modules[package].append(module.split(".")[-1] if module.count(".") > 1 else "")
    lines = ["```mermaid", "flowchart TD"]
    for package in sorted(LAYERS, key=lambda p: (-LAYERS[p], p)):
        names = ", ".join(sorted(m for m in modules[package] if m))
        lines.append(f'    {package}["<b>{package}</b><br/>{ROLES[package]}<br/><i>{names}</i>"]')
    for source, targets in sorted(package_edges(edges).items()):
        if source not in LAYERS:
            continue
        lines.extend(f"    {source} --> {target}" for target in sorted(targets))
    lines.append("```")
    return "\n".join(lines)


if __name__ == "__main__":
    print(mermaid(graph()))
