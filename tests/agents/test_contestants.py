"""The contestant API: the built-ins go through it and nothing else, a user's file
enters wherever an algorithm is named, and a policy trained elsewhere is evaluated
and recorded by the benchmark's protocol (``lkbench eval --policy``)."""

from __future__ import annotations

import dataclasses
import hashlib
import sys
from pathlib import Path

import numpy as np
import pytest

from lkbench.agents.builtin import BUILTINS
from lkbench.agents.discovery import resolve
from lkbench.bench.cells import expand
from lkbench.bench.submissions import submitted_records
from lkbench.bench.suites import load_suite
from lkbench.bench.verify import verify_results
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json
from lkbench.run.train import train
from lkbench.testing import episode_rows, invoke, tiny_config

ROOT = Path(__file__).resolve().parents[2]
PPO = f"{ROOT / 'docs' / 'examples' / 'my_ppo.py'}:make"
SPECS = {name: f"lkbench.agents.builtin:{name.replace('-', '_')}" for name in BUILTINS}


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_a_builtin_named_by_its_factory_is_the_builtin(name):
    assert resolve(SPECS[name]) is BUILTINS[name] is resolve(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_a_builtin_trained_through_its_factory_makes_the_same_record(tmp_path, name):
    by_name, by_spec = tmp_path / "name", tmp_path / "spec"
    train(tiny_config(name, by_name, steps=300))
    train(dataclasses.replace(tiny_config(name, by_spec, steps=300), algo=SPECS[name]))
    configs = [read_json(d / "config.json") for d in (by_name, by_spec)]
    for config in configs:
        del config["out"], config["run"]
    assert configs[0] == configs[1] and configs[0]["algo"] == name
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in episode_rows(by_name)]
    assert strip == [
        {k: v for k, v in r.items() if k != "wall_time_s"} for r in episode_rows(by_spec)
    ]


def test_a_suite_naming_a_builtin_by_its_factory_has_the_same_cells(tmp_path):
    def ids(algo: str) -> list[str]:
        path = tmp_path / f"{algo.replace(':', '-')}.yml"
        path.write_text(
            f"algorithms: ['{algo}']\nterminations: [none]\nscenarios: [racetrack]\nseeds: [0]\n"
        )
        return [c.cell_id for c in expand(load_suite(path))]

    assert ids("lkbench.agents.builtin:qlearn") == ids("qlearn")


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("source", "message"),
    [
        (None, "unknown algorithm 'nosuch'; choose one of qlearn"),
        ("x = 1\n", "has no 'make'"),
        ("def make():\n    return 42\n", "expected a lkbench.agents.contestant.Contestant"),
        ("import nosuchmodule\n", "ModuleNotFoundError: No module named 'nosuchmodule'"),
        (
            "from lkbench.agents.builtin import dqn\nimport dataclasses\n"
            "def make():\n    return dataclasses.replace(dqn, description='mine')\n",
            "its contestant is named 'dqn', which built-in already is",
        ),
    ],
)
def test_a_bad_contestant_is_one_line_and_exit_2(tmp_path, source, message):
    spec = "nosuch" if source is None else f"{_write(tmp_path / 'mine.py', source)}:make"
    result = invoke(
        "train", "--algo", spec, "--scenario", "racetrack", "--out", str(tmp_path / "r")
    )
    assert result.returncode == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r" / "config.json").exists()


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(InputError, match=r"nothere\.py: no such file"):
        resolve(f"{tmp_path / 'nothere.py'}:make")


def test_hyperparameters_as_a_mapping_pass_through_unchecked(tmp_path):
    path = _write(
        tmp_path / "free.py",
        "from lkbench.agents.contestant import Contestant\n"
        "def make():\n"
        "    return Contestant('free', build=print, load=print, "
        "settings={'default': {'total_steps': 10, 'anything': [1, 2]}, 'racetrack': {'k': 3}})\n",
    )
    free = resolve(f"{path}:make")
    assert free.origin == f"file {path}" and free.source == f"{path}:make"
    assert free.hyperparameters("racetrack", {"k": 4}) == {
        "total_steps": 10, "anything": [1, 2], "k": 4,
    }  # fmt: skip
    assert free.identity()["contestant_sha256"] is not None


@pytest.mark.slow
def test_the_worked_example_trains_through_a_suite_and_reaches_the_leaderboard(tmp_path):
    """docs/contestants.md's example: PPO from docs/examples/my_ppo.py in a suite beside
    Q-learning, then its saved model submitted through eval --policy."""
    suite = _write(
        tmp_path / "mine.yml",
        f"algorithms: [qlearn, '{PPO}']\nterminations: [none]\nscenarios: [racetrack]\n"
        f"seeds: [0]\nsteps: {{qlearn: 300, '{PPO}': 256}}\n"
        f"hyperparameters: {{'{PPO}': {{n_steps: 64}}}}\n"
        "max_episode_steps: 120\nlearned_laps: 1\neval_episodes: 1\ncurve_points: 2\n",
    )
    results, boards = tmp_path / "results", tmp_path / "boards"
    ran = invoke("bench", "--suite", str(suite), "--results", str(results), "--workers", "1")
    assert ran.returncode == 0, ran.stderr
    (cell_dir,) = (results / "mine").glob("ppo-*")
    record = read_json(cell_dir / "record.json")
    assert record["cell"]["algo"] == "ppo" and record["summary"]["algo"] == "ppo"
    assert record["cell"]["contestant_source"] == PPO
    assert record["cell"]["identity"]["hyperparameters"]["n_steps"] == 64

    model = cell_dir / "run" / "ppo.zip"
    submitted = invoke(
        "eval", "--policy", str(model), "--scenario", "racetrack", "--results", str(results),
        "--episodes", "1", "--trained-by", "a test",
    )  # fmt: skip
    assert submitted.returncode == 0, submitted.stderr
    (entry,) = submitted_records(results)
    assert entry["cell"]["policy_kind"] == "sb3" and entry["cell"]["trained_by"] == "a test"
    assert invoke("leaderboard", "--results", str(results), "--out", str(boards)).returncode == 0
    assert "| racetrack (highway) | ppo [n_steps=64] | none |" in (boards / "mine.md").read_text()
    page = (boards / "submitted.md").read_text()
    assert "| racetrack (highway) | ppo (submitted) | none |" in page and "a test" in page
    found = verify_results(results)
    assert found.orphans == [] and all("uncommitted" in p for p in found.problems)


def _controller_file(tmp_path: Path) -> Path:
    return _write(
        tmp_path / "controller.py",
        "import numpy as np\n"
        "def drive(obs):\n"
        "    steer = np.clip(10 * obs[0] - 0.3 * obs[1], -1, 1)\n"
        "    return [steer, float(np.clip((0.15 - obs[2]) * 20, 0, 1)), 0.0]\n",
    )


def test_a_callable_and_its_torch_twins_score_the_same(tmp_path):
    """The same controller as a Python callable, a TorchScript module and an exported
    program: one evaluation each, equal numbers, three records."""
    import torch

    class Linear(torch.nn.Module):
        def forward(self, obs: torch.Tensor) -> torch.Tensor:
            steer = torch.clamp(10 * obs[:, 0] - 0.3 * obs[:, 1], -1.0, 1.0)
            accel = torch.clamp((0.15 - obs[:, 2]) * 20, 0.0, 1.0)
            return torch.stack([steer, accel, torch.zeros_like(steer)], dim=1)

    script, exported = tmp_path / "linear.pt", tmp_path / "linear.pt2"
    torch.jit.save(torch.jit.script(Linear()), str(script))
    example = (torch.zeros(1, 23),)
    torch.export.save(torch.export.export(Linear(), example), str(exported))
    results = tmp_path / "results"
    for spec in (f"{_controller_file(tmp_path)}:drive", str(script), str(exported)):
        done = invoke("eval", "--policy", spec, "--scenario", "racetrack", "--episodes", "1",
                      "--results", str(results))  # fmt: skip
        assert done.returncode == 0, done.stderr
    records = submitted_records(results)
    kinds = [r["cell"]["policy_kind"] for r in records]
    assert kinds == ["callable", "torchscript", "torch.export"]
    assert records[0]["eval"]["mean"]["laps"] >= 1
    for other in records[1:]:
        for key in ("laps", "mean_abs_track_pos", "distance_m"):
            assert np.isclose(records[0]["eval"]["mean"][key], other["eval"]["mean"][key])


@pytest.mark.parametrize(
    ("policy", "message"),
    [
        ("nothere.zip", "nothere.zip: no such file"),
        ("module_without_colon", "give file.py:function"),
    ],
)
def test_a_bad_policy_is_one_line_and_exit_2(tmp_path, policy, message):
    result = invoke("eval", "--policy", policy, "--scenario", "racetrack",
                    "--results", str(tmp_path))  # fmt: skip
    assert result.returncode == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_policy_with_a_wrong_action_says_so(tmp_path):
    bad = _write(tmp_path / "bad.py", "def act(obs):\n    return [0.0, 1.0]\n")
    result = invoke("eval", "--policy", f"{bad}:act", "--scenario", "racetrack",
                    "--results", str(tmp_path / "r"))  # fmt: skip
    assert result.returncode == 2 and "an action is 3 finite numbers" in result.stderr
    assert not (tmp_path / "r" / "submitted" / "suite.json").exists()


CLIENT = ROOT / "docs" / "torcs_era_client.py"


@pytest.mark.slow
def test_a_torcs_era_client_process_is_evaluated_through_the_scr_protocol(tmp_path):
    """docs/torcs_era_client.py (stdlib only, snakeoil's wire format, its own beam
    angles) as a submitted policy: lkbench starts it, serves it the evaluation's
    states, and records what it drove."""
    spec = f"scr:{sys.executable} {CLIENT} --port {{port}}"
    done = invoke("eval", "--policy", spec, "--scenario", "racetrack", "--episodes", "1",
                  "--results", str(tmp_path))  # fmt: skip
    assert done.returncode == 0, done.stderr
    (record,) = submitted_records(tmp_path)
    cell = record["cell"]
    assert cell["name"] == "torcs_era_client" and cell["policy_kind"] == "scr-client"
    assert cell["policy_sha256"] == hashlib.sha256(CLIENT.read_bytes()).hexdigest()
    assert record["eval"]["mean"]["laps"] >= 5  # SimpleDriver's logic laps racetrack


@pytest.mark.slow
@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ("--restart-after 50", "the client ended an evaluation episode itself (meta 1)"),
        ("--no-such-option", "no identification from the client (it exited with code 2"),
    ],
)
def test_an_scr_client_that_cannot_be_evaluated_says_why(tmp_path, arguments, message):
    spec = f"scr:{sys.executable} {CLIENT} --port {{port}} {arguments}"
    done = invoke("eval", "--policy", spec, "--scenario", "racetrack", "--episodes", "1",
                  "--results", str(tmp_path))  # fmt: skip
    assert done.returncode == 2 and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
