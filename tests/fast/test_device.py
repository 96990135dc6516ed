"""The batched learners on a named torch device (``batch_learner(device=)``, a GPU's
way in): every tensor a learner makes is made on its device, and on the CPU the
numbers are those of the learner that names no device.

How a test without a GPU checks the first: torch's default device is set to
``meta`` (tensors with no data) while a learner named ``cpu`` trains, so any tensor
made without the learner's device lands on ``meta`` and the first operation mixing
it with the learner's fails."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

from lkbench.agents.builtin import BUILTINS
from lkbench.core.errors import InputError
from lkbench.fast.learners import TORCH_LEARNERS, batch_learner, torch_device
from lkbench.fast.nets import BatchMLP
from lkbench.task.features import feature_set

NAMES = feature_set("lane").names
STEPS = 60


def _learner(algo: str, device: str | None) -> Any:
    """Two agents of ``algo`` that start learning after 10 steps, on small batches."""
    params = BUILTINS[algo].hyperparameters("racetrack", {})
    small = {"learning_starts": 10, "batch_size": 8, "buffer_size": 100}
    fields = {f.name for f in dataclasses.fields(params)}
    params = dataclasses.replace(params, **{k: v for k, v in small.items() if k in fields})
    if device is None:
        return batch_learner(algo, NAMES, params, [3, 4])
    return batch_learner(algo, NAMES, params, [3, 4], device)


def _drive(learner: Any) -> list[np.ndarray]:
    """STEPS steps of made-up observations and rewards (an episode ends every 25),
    with updates; the actions taken, then agent 0's policy on the last observations."""
    rng = np.random.default_rng(0)
    learner.begin(rng.normal(size=(2, len(NAMES))))
    taken = []
    for step in range(1, STEPS + 1):
        taken.append(np.asarray(learner.act(step, STEPS)))
        ended = np.array([step % 25 == 0, False])
        obs = rng.normal(size=(2, len(NAMES)))
        learner.learn(obs, rng.normal(size=2), ended, np.zeros(2, dtype=bool))
        if ended[0]:
            learner.restart(0, rng.normal(size=len(NAMES)))
    taken.append(learner.policy(0)(obs))
    return taken


def _parameters(learner: Any) -> list[torch.Tensor]:
    nets = [v for v in vars(learner).values() if isinstance(v, BatchMLP)]
    nets += [n for v in vars(learner).values() if isinstance(v, list) for n in v
             if isinstance(n, BatchMLP)]  # fmt: skip
    return [t.detach().cpu() for net in nets for t in net.tensors]


@pytest.mark.parametrize("algo", TORCH_LEARNERS)
def test_a_learner_makes_every_tensor_on_its_device_and_keeps_the_cpu_numbers(
    algo: str,
) -> None:
    default = _learner(algo, None)
    expected = _drive(default)
    with torch.device("meta"):  # a tensor made without the learner's device lands here
        named = _learner(algo, "cpu")
        taken = _drive(named)
    for a, b in zip(expected, taken, strict=True):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(_parameters(default), _parameters(named), strict=True):
        assert torch.equal(a, b)
    assert _parameters(named), "no networks found"


def test_the_meta_check_catches_a_tensor_made_without_the_device() -> None:
    """The check above can fail: a learner whose memory ignores its device."""
    with torch.device("meta"):
        learner = _learner("ddac", "cpu")
        learner.memory.rew = torch.zeros(2, 100)  # made without device=: on meta
        with pytest.raises((RuntimeError, NotImplementedError)):
            _drive(learner)


@pytest.mark.parametrize(
    ("algo", "device", "says"),
    [
        ("ddac", "tpu", "device 'tpu'"),
        ("ddac", "mps", "cpu or cuda"),
        ("qlearn", "cuda", "device cuda"),
        ("dqn-noreplay", "cuda:0", "device cuda:0"),
    ],
)
def test_a_device_that_cannot_serve_is_a_one_line_input_error(
    algo: str, device: str, says: str
) -> None:
    with pytest.raises(InputError, match=says) as err:
        _learner(algo, device)
    assert "\n" not in str(err.value)


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a CUDA GPU")
def test_asking_for_a_missing_gpu_says_so() -> None:
    with pytest.raises(InputError, match="no CUDA GPU"):
        torch_device("cuda")


def test_a_numba_learner_on_the_cpu_is_built_as_before() -> None:
    assert _learner("qlearn", "cpu") is not None


def test_train_batch_records_the_device_and_refuses_a_bad_one_before_writing(
    tmp_path: Path,
) -> None:
    from lkbench.core.jsonio import read_json
    from lkbench.run.batch import train_batch
    from lkbench.run.train import TrainConfig

    def config(name: str) -> TrainConfig:
        return TrainConfig("ddac", "racetrack", tmp_path / name, steps=30, max_episode_steps=20)

    with pytest.raises(InputError, match="device 'tpu'"):
        train_batch([config("refused")], device="tpu")
    assert not (tmp_path / "refused" / "config.json").exists()
    train_batch([config("made")], device="cpu")
    assert read_json(tmp_path / "made" / "config.json")["device"] == "cpu"


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA GPU on this machine")
@pytest.mark.parametrize("algo", TORCH_LEARNERS)
def test_a_learner_trains_on_the_gpu_and_exports_a_cpu_agent(algo: str) -> None:
    from lkbench.fast.env import FastEnv

    learner = _learner(algo, "cuda")
    taken = _drive(learner)
    assert all(np.isfinite(a).all() for a in taken)
    env = FastEnv("racetrack", max_steps=20)
    agent = learner.agent(0, env)
    obs, _ = env.reset(seed=0)
    policy_action = learner.policy(0)(obs[None])[0]
    np.testing.assert_array_equal(agent.act(obs), policy_action)
