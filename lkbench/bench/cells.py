"""Cells: one training run plus its evaluations, identified by what defines it.

A cell's identity is the hash of its resolved configuration (algorithm, scenario file
contents (a track set's: every track's file), scheme, seed, budget, reward, resolved
hyperparameters, episode cap, learned laps, evaluation and curve episodes, held-out
tracks and grip bands), of the benchmark protocol, of lkbench's
version and of the digest of its source (:func:`lkbench.core.source.source_digest`):
change any of them and it is another cell, whose results are never confused with the
old one's. Its directory, ``<results>/<suite>/<cell id>/``, holds:

``cell.json``      the cell's configuration (written by the harness before it runs)
``run/``           the training run (``lkbench train``'s run directory)
``eval/``          ``eval.json`` and ``trajectory.csv.xz`` of the final evaluation
``progress.json``  the running cell's episode, steps and best laps (for the display)
``worker.log``     what the cell's process printed, every attempt
``error.json``     the last failure: exit code and traceback (kept for the user)
``record.json``    the finished cell's record, written last and atomically: a cell
                   is finished exactly when this file exists and parses

**Protocol 2** (:data:`PROTOCOL`, docs/benchmark.md): every cell, whatever scheme it
trained under, is evaluated the same way: on the fixed evaluation seeds, under scheme
``none`` (the car drives on off the road, so leaving it shows in the off-track share),
episodes as long as the suite's cap, at the end of its budget; and at
``curve_points`` evenly spaced points of the budget (the learning curve). Records of
protocol 1 (evaluated under the training scheme, at a ``stop_when_learned`` stop)
stay readable; the leaderboards say which protocol each row used.

A suite also has one **reference cell** per scenario and scripted driver
(:class:`ReferenceCell`, ids ``ref-<driver>-<scenario>-<hash>``): the driver evaluated
by the same protocol, no training; its record holds the evaluation only. Leaderboards
read their reference rows from these records, so publishing never simulates.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from lkbench.bench.suites import Suite, estimate_cell_seconds
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json
from lkbench.core.source import source_digest
from lkbench.core.version import __version__
from lkbench.run.evaluation import EVAL_TERMINATION
from lkbench.run.rundir import CELL_EVAL, CELL_RUN, EvalDir, RunDir
from lkbench.scenario import Scenario
from lkbench.scenario import load as load_scenario
from lkbench.scenario.tracksets import head, is_track_set, set_sha256, set_slug, track_set
from lkbench.task.sensors import SENSOR_CONVENTION
from lkbench.task.termination import termination as termination_scheme

RECORD = "record.json"
CELL = "cell.json"
PROGRESS = "progress.json"
ERROR = "error.json"
LOG = "worker.log"
#: The cell's training run and its evaluation (subdirectories of the cell's).
RUN, EVAL = CELL_RUN, CELL_EVAL
#: The benchmark protocol the cells of this lkbench follow (see the module docstring).
PROTOCOL = 2


def run_dir(cell_dir: Path) -> RunDir:
    """The training run of the cell in ``cell_dir``."""
    return RunDir(cell_dir / RUN)


def eval_dir(cell_dir: Path) -> EvalDir:
    """The evaluation of the cell in ``cell_dir``."""
    return EvalDir(cell_dir / EVAL)


def scenario_name(scenario: str) -> str:
    """A bundled name as given, a scenario file's stem, a track set without brackets
    (``gen-medium-1000-1010``): what a cell id names."""
    if is_track_set(scenario):
        return set_slug(scenario)
    return Path(scenario).stem if scenario.endswith(".xml") else scenario


def scenario_and_hash(scenario: str) -> tuple[Scenario, str]:
    """A cell's scenario (a set's: its first track's, under the set's name) and the
    SHA-256 of its file (a set's: of all its tracks' files)."""
    if is_track_set(scenario):
        first = load_scenario(track_set(scenario)[0])
        return dataclasses.replace(first, name=scenario), set_sha256(scenario)
    sc = load_scenario(scenario)
    return sc, hashlib.sha256(Path(sc.source).read_bytes()).hexdigest()


def scored_training_tracks(scenario: str, test_tracks: str) -> str:
    """The tracks of a training set a cell's training score is taken on: its first
    ones, as many as the held-out set has (``gen-medium[1000:1020]`` of 100)."""
    return head(scenario, len(track_set(test_tracks)))


def identity_digest(identity: dict[str, Any]) -> str:
    """The first 12 hex digits of the SHA-256 of an identity's sorted JSON."""
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Cell:
    """One cell of a suite's grid, resolved (every default made explicit)."""

    suite: str
    algo: str
    scenario: str
    termination: str
    seed: int
    steps: int
    reward: str
    max_episode_steps: int
    learned_laps: int
    eval_episodes: int
    curve_points: int = 0
    """Evaluations at evenly spaced points of the budget (the learning curve)."""
    curve_episodes: int = 1
    hp: dict[str, Any] = field(default_factory=dict)
    """The suite's hyperparameter overrides for this algorithm."""
    stop_when_learned: bool = False
    """Training ends with the first episode of the learned laps (the suite's key)."""
    path: str = "reference"
    """The simulation path that runs the cell (``reference`` or ``fast``)."""
    device: str = "cpu"
    """Where its learner computes: the suite's device for a torch learner on the fast
    path (a GPU's run is another sample, so the device is part of the id), else cpu."""
    test_tracks: str | None = None
    """The held-out track set the cell is scored on (docs/generalization.md)."""
    test_episodes: int = 1
    grip_band: tuple[float, float] | None = None
    """Each training episode's grip drawn from this band (None: the scenario's)."""
    test_grip_band: tuple[float, float] | None = None
    """A held-out grip band the held-out tracks are also scored under."""
    contestant_source: str | None = None
    """The spec that finds a contestant from outside lkbench (None: by its name)."""
    protocol: int = PROTOCOL
    identity: dict[str, Any] = field(default_factory=dict, compare=False)
    """What the id hashes: this configuration, the resolved hyperparameters, the
    scenario file's hash, lkbench's version, source digest and sensor convention."""

    @property
    def scenario_name(self) -> str:
        return scenario_name(self.scenario)

    @property
    def cell_id(self) -> str:
        digest = identity_digest(self.identity)
        return f"{self.algo}-{self.scenario_name}-{self.termination}-s{self.seed}-{digest}"

    @property
    def label(self) -> str:
        algo = self.algo if not self.hp else f"{self.algo} [{overrides_label(self.hp)}]"
        return f"{algo} {self.scenario_name} {self.termination} {self.reward} seed {self.seed}"

    def estimate_seconds(self) -> float:
        episodes = self.eval_episodes
        if self.test_tracks:  # the held-out set (each band) and as many training tracks
            sets = 3 if self.test_grip_band else 2
            episodes += sets * len(track_set(self.test_tracks)) * self.test_episodes
        return estimate_cell_seconds(
            self.algo, self.steps, episodes, self.max_episode_steps, self.path,
            curve_episodes=self.curve_points * self.curve_episodes,
        )  # fmt: skip

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self) | {"cell_id": self.cell_id}


def code_identity() -> dict[str, Any]:
    """What every cell id of this code hashes besides its configuration: the protocol,
    lkbench's version, its source digest and its sensor convention."""
    return {
        "protocol": PROTOCOL,
        "lkbench": __version__,
        "source_sha256": source_digest(),
        "sensor_convention": SENSOR_CONVENTION,
    }


def learner_device(suite: Suite, algo: str) -> str:
    """The device a cell of ``algo`` trains on: the suite's for the fast path's torch
    learners; the CPU for the rest (numba learners, the reference path, contestants)."""
    from lkbench.fast.learners import TORCH_LEARNERS

    return suite.device if suite.path == "fast" and algo in TORCH_LEARNERS else "cpu"


def overrides_label(hp: dict[str, Any]) -> str:
    """``key=value; ...`` in key order (JSON values), ``-`` when there are none."""
    if not hp:
        return "-"
    return "; ".join(f"{k}={json.dumps(v, sort_keys=True)}" for k, v in sorted(hp.items()))


def expand(suite: Suite) -> list[Cell]:
    """The suite's grid, in a stable order (scenario, reward, algorithm, override set,
    scheme, seed)."""
    from lkbench.task.rewards import DEFAULT_REWARD

    cells = []
    for scenario in suite.scenarios:
        sc, scenario_sha = scenario_and_hash(scenario)
        rewards = suite.rewards or (DEFAULT_REWARD,)
        for reward, algo in itertools.product(rewards, suite.algorithms):
            for hp in suite.override_sets(algo):
                cells.extend(_cells_of(suite, sc, scenario, scenario_sha, reward, algo, hp))
    return cells


def _cells_of(
    suite: Suite, sc: Scenario, scenario: str, scenario_sha: str, reward: str, algo: str, hp: dict
) -> list[Cell]:
    """The cells of one (scenario, reward, algorithm, override set): scheme x seed."""
    from lkbench.agents.contestant import as_dict, budget, with_budget
    from lkbench.agents.discovery import resolve

    cells = []
    contestant = resolve(algo)
    params = contestant.hyperparameters(sc.name, hp)
    steps = suite.steps.get(algo) or budget(params)
    if not steps:
        raise InputError(
            f"{suite.source}: {contestant.name} has no total_steps in its settings; "
            f"give steps.{algo} in the suite"
        )
    params = with_budget(params, steps)  # the budget the cell runs
    outside = contestant.identity()  # empty for the built-ins
    held_out = held_out_config(suite)
    held_out_sha = (
        {"test_tracks_sha256": set_sha256(suite.test_tracks)} if suite.test_tracks else {}
    )
    for termination, seed in itertools.product(suite.terminations, suite.seeds):
        config: dict[str, Any] = (
            {
                "algo": contestant.name,
                "scenario": scenario,
                "termination": termination,
                "seed": seed,
                "steps": steps,
                "reward": reward,
                "max_episode_steps": suite.max_episode_steps or sc.episode.max_steps,
                "learned_laps": suite.learned_laps or sc.episode.learned_laps,
                "eval_episodes": suite.eval_episodes,
                "curve_points": suite.curve_points,
                "curve_episodes": suite.curve_episodes,
                "hp": hp,
                "stop_when_learned": suite.stop_when_learned,
                "path": suite.path,
                "device": learner_device(suite, contestant.name),
            }
            | ({"contestant_source": contestant.source} if outside else {})
            | held_out
        )
        identity = (
            config
            | outside
            | code_identity()
            | {
                "scenario": sc.name,
                "scenario_sha256": scenario_sha,
                "hyperparameters": as_dict(params),
                "termination_revision": termination_scheme(termination).revision,
                "eval_termination": EVAL_TERMINATION,
            }
            | held_out_sha
        )
        cells.append(Cell(suite=suite.name, identity=identity, **config))
    return cells


def held_out_config(suite: Suite) -> dict[str, Any]:
    """A cell's training grip band, held-out tracks, episodes and grip band (only the
    keys its suite gives: other cells' ids stay as they were)."""
    config: dict[str, Any] = {"grip_band": suite.grip_band}
    if suite.test_tracks is not None:
        config |= {"test_tracks": suite.test_tracks, "test_episodes": suite.test_episodes}
        config["test_grip_band"] = suite.test_grip_band
    return {key: value for key, value in config.items() if value is not None}


#: The scripted drivers every suite records on each of its scenarios: the reference rows
#: of its leaderboard (they never leave the road, so scheme ``none`` is theirs).
REFERENCE_DRIVERS = ("centerline", "scr-simple")


@dataclass(frozen=True)
class ReferenceCell:
    """A scripted reference driver on one scenario, evaluated by the one evaluation
    protocol (no training): recorded like a cell, so that publishing never simulates."""

    suite: str
    driver: str
    scenario: str
    max_episode_steps: int
    eval_episodes: int
    identity: dict[str, Any] = field(default_factory=dict, compare=False)
    termination: str = EVAL_TERMINATION
    seed: int = 0
    """The driver's seed (``make_policy``); evaluation episodes have their fixed seeds."""
    steps: int = 0
    """No training steps."""
    path: str = "reference"
    protocol: int = PROTOCOL

    @property
    def algo(self) -> str:
        return self.driver

    @property
    def scenario_name(self) -> str:
        return scenario_name(self.scenario)

    @property
    def cell_id(self) -> str:
        return f"ref-{self.driver}-{self.scenario_name}-{identity_digest(self.identity)}"

    @property
    def label(self) -> str:
        return f"{self.driver} (scripted) {self.scenario_name} reference"

    def estimate_seconds(self) -> float:
        tracks = len(track_set(self.scenario)) if is_track_set(self.scenario) else 1
        return estimate_cell_seconds(
            self.driver, 0, tracks * self.eval_episodes, self.max_episode_steps
        )

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self) | {"cell_id": self.cell_id, "kind": "reference"}


def reference_cells(suite: Suite) -> list[ReferenceCell]:
    """The suite's reference cells: each scenario (in the suite's order) x each driver,
    at the cap its training cells run with; with held-out tracks, the scored training
    tracks of each set and the held-out set instead, ``test_episodes`` a track."""
    if suite.test_tracks is None:
        return references_of(
            suite.name, suite.scenarios, suite.max_episode_steps, suite.eval_episodes,
            path=suite.path,
        )  # fmt: skip
    scored = [scored_training_tracks(s, suite.test_tracks) for s in suite.scenarios]
    sets = list(dict.fromkeys([*scored, suite.test_tracks]))
    return references_of(
        suite.name, sets, suite.max_episode_steps, suite.test_episodes, path=suite.path
    )


def references_of(
    suite: str,
    scenarios: Iterable[str],
    max_episode_steps: int | None,
    eval_episodes: int,
    caps: dict[str, int] | None = None,
    path: str = "reference",
) -> list[ReferenceCell]:
    """Reference cells of ``scenarios``; ``caps`` (scenario name -> episode cap) gives
    the cap of results whose cells ran with another than today's default."""
    cells = []
    for scenario in scenarios:
        sc, sha = scenario_and_hash(scenario)
        cap = (caps or {}).get(sc.name) or max_episode_steps or sc.episode.max_steps
        for driver in REFERENCE_DRIVERS:
            identity = code_identity() | {
                "reference": driver,
                "scenario": sc.name,
                "scenario_sha256": sha,
                "max_episode_steps": cap,
                "eval_episodes": eval_episodes,
                "path": path,
            }
            cells.append(
                ReferenceCell(suite, driver, scenario, cap, eval_episodes, identity, path=path)
            )
    return cells


def is_reference(cell: dict[str, Any]) -> bool:
    """Whether a cell.json (or a record's ``cell``) is a reference driver's."""
    return cell.get("kind") == "reference"


def is_evaluation_only(cell: dict[str, Any]) -> bool:
    """Whether a record holds an evaluation and no training: a reference driver's, or
    a submitted policy's (:mod:`lkbench.bench.submissions`)."""
    return cell.get("kind") in ("reference", "submitted")


#: A cell of a suite's results directory: a training cell or a reference cell.
AnyCell = Cell | ReferenceCell


class Status(Enum):
    FINISHED = "finished"
    PENDING = "pending"
    CORRUPT = "corrupt"
    """A record.json that does not parse (truncated on disk): the cell runs again."""


def status(cell_dir: Path) -> Status:
    record = cell_dir / RECORD
    if not record.exists():
        return Status.PENDING
    try:
        data = read_json(record)
    except (ValueError, OSError):
        return Status.CORRUPT
    if not isinstance(data, dict) or data.get("cell_id") != cell_dir.name:
        return Status.CORRUPT
    return Status.FINISHED


def read_record(cell_dir: Path) -> dict[str, Any]:
    return read_json(cell_dir / RECORD)
