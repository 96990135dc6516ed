"""Benchmark suites: YAML files naming the grid of cells and how each is trained.

A suite is data, like the hyperparameter files: ``lkbench/suites/<name>.yml`` for the
bundled ones (the suites a user runs), ``experiments/<name>.yml`` of a clone for the
tuning suites, any path for a user's. Its keys, their types and defaults, with an
example of each feature: ``docs/suite-format.md`` (its examples are tested). Every
other key is an error naming the file and line; all problems are reported at once.

The grid is the product algorithms x terminations x scenarios x seeds (x rewards, x
each algorithm's override sets).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from lkbench.core.errors import InputError
from lkbench.core.paths import bundled_names, resolve_input
from lkbench.scenario import Problem, ProblemsError, ScenarioError, resolve

#: Rough training throughput (env steps per second, one process, this 2-core machine)
#: for estimates only; measured by the quick suite (see docs/benchmark.md).
STEPS_PER_SECOND = {
    "qlearn": 2500.0,
    "dqn": 420.0,
    "dqn-noreplay": 280.0,
    "ddac": 300.0,
    "td3": 300.0,
    "sac": 170.0,
}
#: Training throughput per seed of the fast path over the reference path's, idle
#: machine: the marginal rate between budgets of 3,000 and 6,000 steps, where a run's
#: fixed costs cancel (benchmarks/fast_speed.py --steps 3000 --batch 20, 2026-12-18,
#: docs/fast-path.md "Speed").
FAST_SPEEDUP = {
    "qlearn": 14.1, "dqn": 11.1, "dqn-noreplay": 36.1, "ddac": 10.4, "td3": 9.2, "sac": 12.0,
}  # fmt: skip
#: The fast path's wall seconds per seed and training step over whole cells of the
#: paper grid (batches of 20 seeds, curve points and evaluations included; the
#: records of 2183d217), for the algorithms it has: 1.8-3.3x the short budgets' rates
#: above, which leave out what a whole cell pays besides training. Estimates order a
#: suite's batches longest first. DQN without replay's replay kernel was vectorized
#: after those records, so its rate here overstates it.
FAST_SECONDS_PER_STEP = {
    "qlearn": 92.1e-6, "dqn": 378.1e-6, "dqn-noreplay": 272.7e-6, "ddac": 628.1e-6,
}  # fmt: skip
#: Evaluation steps per second (deterministic actions, no learning) and the fixed
#: cost of a cell's process (interpreter, torch import, env build).
EVAL_STEPS_PER_SECOND = 1500.0
#: The fast path's learning-curve evaluations, batched and compiled
#: (lkbench/run/batch_evaluation.py): the paper grid's batches of 31689790 spent
#: about 12,000 curve steps per second beyond training and final evaluation.
FAST_CURVE_STEPS_PER_SECOND = 12000.0
CELL_STARTUP_S = 4.0


#: The simulation paths a suite can run on (see ``Suite.path``).
PATHS = ("reference", "fast")
#: The devices a fast-path suite's torch learners can name (see ``Suite.device``).
DEVICE_FORM = re.compile(r"cpu|cuda(:[0-9]+)?")


class SuiteError(ProblemsError):
    """A suite file (or name) that cannot be used."""


@dataclass(frozen=True)
class Suite:
    """A validated suite (see the module docstring for each field)."""

    name: str
    algorithms: tuple[str, ...]
    terminations: tuple[str, ...]
    scenarios: tuple[str, ...]
    """Bundled names as given, or absolute paths of scenario files."""
    seeds: tuple[int, ...]
    description: str = ""
    rewards: tuple[str, ...] = ()
    """Empty: the env's default reward."""
    steps: dict[str, int] = field(default_factory=dict)
    hyperparameters: dict[str, tuple[dict[str, Any], ...]] = field(default_factory=dict)
    """Each algorithm's override sets (one cell each); absent: its YAML as it is."""
    max_episode_steps: int | None = None
    learned_laps: int | None = None
    eval_episodes: int = 3
    curve_points: int = 10
    """Evaluations at evenly spaced points of the budget (0: none): the curves."""
    curve_episodes: int = 1
    """Episodes of each curve point (the first of the fixed evaluation seeds)."""
    stop_when_learned: bool = False
    reported: bool = False
    """Its numbers are published (README, docs): it refuses to run from uncommitted
    code unless told ``--allow-dirty``."""
    path: str = "reference"
    """Which simulation runs the cells: ``reference`` (highway-env and SUMO through
    their APIs, SB3) or ``fast`` (lkbench.fast: batched, compiled)."""
    device: str = "cpu"
    """Where the fast path's torch learners (DQN, DDAC, TD3, SAC) compute: ``cpu`` or
    ``cuda`` (``cuda:N``); the other learners and the reference path use the CPU."""
    test_tracks: str | None = None
    """A set of held-out tracks (``gen-medium[0:50]``) every cell is scored on besides
    its own evaluation (docs/generalization.md); None: none."""
    test_episodes: int = 1
    """Evaluation episodes on each held-out track (and each training track scored)."""
    grip_band: tuple[float, float] | None = None
    """Each training episode's tyre grip drawn from this band (None: the scenario's)."""
    test_grip_band: tuple[float, float] | None = None
    """A held-out grip band the held-out tracks are also scored under."""
    source: str = ""

    @property
    def size(self) -> int:
        variants = sum(len(self.override_sets(a)) for a in self.algorithms)
        grid = variants * len(self.terminations) * len(self.scenarios)
        return grid * len(self.seeds) * max(1, len(self.rewards))

    def override_sets(self, algo: str) -> tuple[dict[str, Any], ...]:
        return self.hyperparameters.get(algo, ({},))


_LIST_KEYS = ("algorithms", "terminations", "scenarios", "seeds")
_KNOWN = ({f.name for f in dataclasses.fields(Suite)} - {"name", "source", "rewards"}) | {"reward"}


def suites_dir() -> Path:
    return Path(str(resources.files("lkbench.suites")))


def experiments_dirs() -> list[Path]:
    """Where the tuning suites live: ``experiments/`` of the working directory, and of
    the source tree of an editable install (the wheel ships only the reported suites)."""
    candidates = [Path.cwd() / "experiments", Path(__file__).resolve().parents[2] / "experiments"]
    found: list[Path] = []
    for candidate in candidates:
        if candidate.is_dir() and candidate.resolve() not in {f.resolve() for f in found}:
            found.append(candidate)
    return found


def _search_path(include_experiments: bool = True) -> list[Path]:
    return [suites_dir(), *(experiments_dirs() if include_experiments else [])]


def bundled_suites(include_experiments: bool = False) -> list[str]:
    """The suites ``lkbench bench --suite NAME`` finds: the bundled ones, and with
    ``include_experiments`` the tuning suites of ``experiments/``."""
    return bundled_names(_search_path(include_experiments), ".yml")


def suite_path(name_or_path: str | Path) -> Path:
    """A bundled (or experiments/) suite's name, or a suite file, -> its path."""
    return resolve_input(name_or_path, _search_path(), (".yml", ".yaml"), "suite", SuiteError)


def load_suite(name_or_path: str | Path) -> Suite:
    """Read and validate a suite; every problem is reported at once (SuiteError)."""
    path = suite_path(name_or_path)
    file = str(path)
    try:
        node = yaml.compose(path.read_text())
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = mark.line + 1 if mark else 0
        raise SuiteError([Problem(file, line, f"not valid YAML: {err}")]) from None
    if not isinstance(data, dict):
        raise SuiteError([Problem(file, 1, "a suite is a mapping of keys (see lkbench suites)")])
    lines = {k.value: k.start_mark.line + 1 for k, _ in node.value} if node else {}
    problems: list[Problem] = []

    def report(key: str, message: str) -> None:
        problems.append(Problem(file, lines.get(key.split(".")[0], 0), message))

    for key in sorted(set(data) - _KNOWN):
        report(key, f"unknown key {key!r}; known: {', '.join(sorted(_KNOWN))}")
    for key in _LIST_KEYS:
        if key not in data:
            problems.append(Problem(file, 0, f"missing key {key!r}"))
    if problems:
        raise SuiteError(problems)
    values = {k: v for k, v in data.items() if k in _KNOWN}
    _check_values(values, path.parent, report)
    if problems:
        raise SuiteError(problems)
    base = path.parent
    return Suite(
        name=path.stem,
        algorithms=tuple(algorithm_ref(a, base) for a in values["algorithms"]),
        terminations=tuple(values["terminations"]),
        scenarios=tuple(_scenario_ref(s, path.parent) for s in values["scenarios"]),
        seeds=tuple(values["seeds"]),
        description=str(values.get("description") or ""),
        rewards=_as_tuple(values.get("reward")),
        steps={algorithm_ref(a, base): n for a, n in (values.get("steps") or {}).items()},
        hyperparameters={
            algorithm_ref(algo, base): tuple(dict(o) for o in _as_list(overrides))
            for algo, overrides in (values.get("hyperparameters") or {}).items()
        },
        max_episode_steps=values.get("max_episode_steps"),
        learned_laps=values.get("learned_laps"),
        eval_episodes=values.get("eval_episodes", 3),
        curve_points=values.get("curve_points", 10),
        curve_episodes=values.get("curve_episodes", 1),
        stop_when_learned=values.get("stop_when_learned", False),
        reported=values.get("reported", False),
        path=values.get("path", "reference"),
        device=values.get("device", "cpu"),
        test_tracks=values.get("test_tracks"),
        test_episodes=values.get("test_episodes", 1),
        grip_band=_band(values.get("grip_band")),
        test_grip_band=_band(values.get("test_grip_band")),
        source=file,
    )


def with_path(suite: Suite, path: str | None, device: str | None = None) -> Suite:
    """The suite on another simulation path or device (``lkbench bench --path
    --device``); None keeps the suite's."""
    if path is not None and path not in PATHS:
        raise InputError(f"--path: choose one of {', '.join(PATHS)}, not {path!r}")
    if device is not None and not DEVICE_FORM.fullmatch(device):
        raise InputError(f"--device: cpu, cuda or cuda:N, not {device!r}")
    chosen = dataclasses.replace(suite, path=path or suite.path, device=device or suite.device)
    if chosen.device != "cpu" and chosen.path != "fast":
        raise InputError(
            f"device {chosen.device}: only the fast path's learners use a device; the "
            "reference path trains on the CPU (--path fast)"
        )
    return chosen


def _as_tuple(value: str | list[str] | None) -> tuple[str, ...]:
    if value is None:
        return ()
    return (value,) if isinstance(value, str) else tuple(value)


def _as_list(value: Any) -> list[Any]:
    return value if isinstance(value, list) else [value]


def _scenario_ref(name: str, base: Path) -> str:
    """A bundled name stays a name; a file is made absolute (relative to the suite)."""
    if name.endswith(".xml"):
        return str((base / name).resolve())
    return name


def algorithm_ref(spec: str, base: Path) -> str:
    """A contestant's name or ``module:factory`` stays as given; ``file.py:factory`` is
    made absolute (relative to the suite), so that every worker finds the file."""
    target, sep, attribute = spec.rpartition(":")
    if sep and target.endswith(".py"):
        return f"{(base / target).expanduser().resolve()}:{attribute}"
    return spec


def _is_positive_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value > 0


def _check_values(values: dict[str, Any], base: Path, report) -> None:
    """Check every value's type and name; ``report(key, message)`` for each problem."""
    from lkbench.agents.discovery import resolve as resolve_contestant
    from lkbench.task.rewards import REWARDS
    from lkbench.task.termination import TERMINATIONS

    names: dict[str, Mapping[str, object]] = {"terminations": TERMINATIONS}
    for key in _LIST_KEYS:
        items = values[key]
        if not isinstance(items, list) or not (items or key == "algorithms"):
            report(key, f"{key!r} must be a non-empty list")
            continue
        if len(set(map(repr, items))) != len(items):
            report(key, f"{key!r} lists an entry twice")
        for item in items:
            if key == "seeds":
                if not isinstance(item, int) or isinstance(item, bool) or item < 0:
                    report(key, f"seeds must be non-negative integers, got {item!r}")
            elif not isinstance(item, str):
                report(key, f"{key!r} entries must be names, got {item!r}")
            elif key in names and item not in names[key]:
                report(key, f"unknown {key[:-1]} {item!r}; choose from {', '.join(names[key])}")
            elif key == "algorithms":
                try:
                    resolve_contestant(algorithm_ref(item, base))
                except InputError as err:
                    report(key, str(err))
            elif key == "scenarios":
                _check_scenario(item, base, lambda m: report("scenarios", m))
    rewards = values.get("reward")
    if isinstance(rewards, str):
        rewards = [rewards]
    if rewards is not None and (not isinstance(rewards, list) or not rewards):
        report("reward", "reward must be a reward's name or a non-empty list of them")
    for reward in rewards or []:
        if reward not in REWARDS:
            report("reward", f"unknown reward {reward!r}; choose from {', '.join(REWARDS)}")
    algos = set(values["algorithms"]) if isinstance(values["algorithms"], list) else set()
    for key in ("steps", "hyperparameters"):
        table = values.get(key) or {}
        if not isinstance(table, dict):
            report(key, f"{key!r} must map algorithm names to values")
            continue
        for algo, value in table.items():
            if algo not in algos:
                report(key, f"{key}.{algo}: {algo!r} is not one of the suite's algorithms")
            elif key == "steps" and not _is_positive_int(value):
                report(key, f"steps.{algo} must be a positive integer, got {value!r}")
            elif key == "hyperparameters":
                _check_override_sets(
                    algorithm_ref(algo, base), value, lambda m: report("hyperparameters", m)
                )
    _check_tracks(values, report)
    _check_bands(values, report)
    for key in (
        "max_episode_steps", "learned_laps", "eval_episodes", "curve_episodes", "test_episodes"
    ):  # fmt: skip
        value = values.get(key)
        if value is not None and not _is_positive_int(value):
            report(key, f"{key} must be a positive integer, got {value!r}")
    points = values.get("curve_points", 0)
    if not isinstance(points, int) or isinstance(points, bool) or points < 0:
        report("curve_points", f"curve_points must be 0 or a positive integer, got {points!r}")
    for key in ("stop_when_learned", "reported"):
        if not isinstance(values.get(key, False), bool):
            report(key, f"{key} must be true or false")
    if values.get("path", "reference") not in PATHS:
        report("path", f"path must be one of {', '.join(PATHS)}, got {values.get('path')!r}")
    device = values.get("device", "cpu")
    if not isinstance(device, str) or not DEVICE_FORM.fullmatch(device):
        report("device", f"device must be cpu, cuda or cuda:N, got {device!r}")
    elif device != "cpu" and values.get("path", "reference") != "fast":
        report("device", "device: only the fast path's learners use a device (path: fast)")
    if isinstance(values.get("description"), dict | list):
        report("description", "description must be text")


def _band(value: list[float] | None) -> tuple[float, float] | None:
    return None if value is None else (float(value[0]), float(value[1]))


def _check_bands(values: dict[str, Any], report) -> None:
    """``grip_band`` and ``test_grip_band``: [lo, hi] within the grips a band may span;
    a held-out band needs held-out tracks to score on."""
    from lkbench.task.env import GRIP_LIMITS, check_band

    for key in ("grip_band", "test_grip_band"):
        value = values.get(key)
        if value is None:
            continue
        numbers = isinstance(value, list) and len(value) == 2
        if not numbers or not all(isinstance(v, int | float) for v in value):
            report(key, f"{key} must be [LO, HI] (grips, e.g. [0.8, 1.0]), got {value!r}")
            continue
        try:
            check_band(value, key, GRIP_LIMITS)
        except InputError as err:
            report(key, str(err))
    if values.get("test_grip_band") is not None and values.get("test_tracks") is None:
        report("test_grip_band", "test_grip_band scores the held-out tracks: give test_tracks")


def _check_scenario(item: str, base: Path, report) -> None:
    """A bundled scenario, a scenario file or a track set (its slice checked)."""
    from lkbench.scenario.tracksets import is_track_set, track_set

    try:
        if is_track_set(item):
            track_set(item)
        else:
            resolve(_scenario_ref(item, base))
    except ScenarioError as err:
        report(f"scenario {item!r}: {err.problems[0].message}")
    except InputError as err:
        report(str(err))


def _check_tracks(values: dict[str, Any], report) -> None:
    """A track set to train on needs the suite's episode cap (its tracks' own differ);
    ``test_tracks`` is a track set sharing no track with one trained on."""
    from lkbench.scenario.tracksets import check_split, is_track_set

    scenarios = values["scenarios"] if isinstance(values["scenarios"], list) else []
    sets = [s for s in scenarios if isinstance(s, str) and is_track_set(s)]
    if sets and values.get("max_episode_steps") is None:
        report("scenarios", f"{sets[0]}: a suite training on a track set gives max_episode_steps")
    test = values.get("test_tracks")
    if test is None:
        return
    if not isinstance(test, str) or not is_track_set(test):
        report("test_tracks", f"test_tracks must be a track set (gen-medium[0:50]), got {test!r}")
        return
    if len(sets) != len(scenarios):
        report("test_tracks", "a suite with test_tracks trains on track sets only (one track: "
               "gen-medium[1000:1001])")  # fmt: skip
    for spec in sets:
        try:
            check_split(spec, test)
        except InputError as err:
            report("test_tracks", str(err))


def _check_override_sets(algo: str, value: Any, report) -> None:
    """A mapping of overrides, or a non-empty list of distinct mappings (a sweep)."""
    sets = _as_list(value)
    if not sets or not all(isinstance(o, dict) for o in sets):
        report(f"hyperparameters.{algo} must map names to values, or list such mappings")
        return
    if len({repr(sorted(o.items())) for o in sets}) != len(sets):
        report(f"hyperparameters.{algo} lists an override set twice")
    for overrides in sets:
        problem = _hyperparameter_problem(algo, overrides)
        if problem:
            report(f"hyperparameters.{algo}: {problem}")


def _hyperparameter_problem(algo: str, overrides: dict[str, Any]) -> str | None:
    """What is wrong with a suite's overrides for ``algo`` (unknown key, bad type or
    range), checked as ``--hp`` is; None when they resolve."""
    from lkbench.agents.discovery import resolve as resolve_contestant

    try:
        resolve_contestant(algo).hyperparameters("default", overrides)
    except ValueError as err:
        return str(err)
    return None


def estimate_cell_seconds(
    algo: str,
    steps: int,
    eval_episodes: int,
    episode_steps: int,
    path: str = "reference",
    curve_episodes: int = 0,
) -> float:
    """A rough wall time of one cell on this kind of machine (for ETAs and --dry-run);
    on the fast path, a cell's share of its batch's time. ``curve_episodes``: the
    learning curve's evaluation episodes, which the fast path runs in batch."""
    if path == "fast" and algo in FAST_SECONDS_PER_STEP:
        return steps * FAST_SECONDS_PER_STEP[algo]
    train = steps / STEPS_PER_SECOND.get(algo, 250.0)
    evaluation = eval_episodes * episode_steps / EVAL_STEPS_PER_SECOND
    if path == "fast":
        curve = curve_episodes * episode_steps / FAST_CURVE_STEPS_PER_SECOND
        return (CELL_STARTUP_S + train) / FAST_SPEEDUP.get(algo, 1.0) + evaluation + curve
    evaluation += curve_episodes * episode_steps / EVAL_STEPS_PER_SECOND
    return CELL_STARTUP_S + train + evaluation
