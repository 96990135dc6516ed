"""Batched training on the fast path against the reference trainer."""

from __future__ import annotations

import dataclasses
import math
import shutil

import numpy as np
import pytest
import torch

from lkbench import scenario as scenario_io
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json
from lkbench.run.batch import train_batch
from lkbench.run.curve import read_curve
from lkbench.run.rundir import RunDir
from lkbench.run.train import TrainConfig, train
from lkbench.scenario.xml import to_xml
from lkbench.testing import TINY_HYPERPARAMETERS, episode_rows


def _alone(tmp_path, name: str):
    """A bundled scenario without opponents, as a file (runs take files or names), with
    the SUMO network files it names beside it."""
    shutil.copytree(scenario_io.bundled_dir() / "sumo", tmp_path / "sumo", dirs_exist_ok=True)
    sc = scenario_io.load(name)
    alone = dataclasses.replace(sc, opponents=dataclasses.replace(sc.opponents, count=0))
    path = tmp_path / f"{name}-alone.xml"
    path.write_bytes(to_xml(alone))
    return str(path)


@pytest.mark.parametrize("name", ["racetrack", "sumo-oval"])
def test_batched_q_learning_learns_what_the_reference_agent_learns(tmp_path, name):
    """Two seeds under two schemes in one batch: each run's episodes, curve and table
    equal the reference trainer's run of the same configuration, to the last bit."""
    scenario = _alone(tmp_path, name)
    configs = [
        TrainConfig(
            "qlearn",
            scenario,
            tmp_path / f"fast-{t}-{s}",
            termination=t,
            seed=s,
            steps=1500,
            max_episode_steps=300,
            curve_points=3,
        )
        for t in ("none", "out-of-track")
        for s in (0, 1)
    ]
    train_batch(configs)
    for config in configs:
        reference = dataclasses.replace(config, out=tmp_path / f"ref-{config.out.name}")
        train(reference)
        assert episode_rows(config.out) == episode_rows(reference.out)
        fast_curve, ref_curve = (read_curve(RunDir(c.out).curve) for c in (config, reference))
        assert fast_curve == ref_curve and fast_curve
        tables = [np.load(c.out / "qlearn.npz")["weights"] for c in (config, reference)]
        assert np.array_equal(*tables)
        recorded = read_json(RunDir(config.out).config)
        assert recorded["path"] == "fast"
        assert read_json(RunDir(config.out).summary)["steps_trained"] == 1500


def test_a_batch_refuses_runs_that_do_not_share_their_settings(tmp_path):
    a = TrainConfig("qlearn", "racetrack", tmp_path / "a", steps=100)
    with pytest.raises(InputError, match="must share steps"):
        train_batch([a, dataclasses.replace(a, out=tmp_path / "b", steps=200)])
    mine = tmp_path / "mine.py"
    mine.write_text(
        "from lkbench.agents.contestant import Contestant\n"
        "def make():\n    return Contestant('mine', build=print, load=print)\n"
    )
    with pytest.raises(InputError, match="the fast path runs the built-in agents only"):
        train_batch([dataclasses.replace(a, algo=f"{mine}:make")])
    from lkbench.fast.learners import batch_learner

    with pytest.raises(InputError, match="no batched learner"):
        batch_learner("ppo", ("trackPos",), None, [0])


def _close(a: list[dict[str, str]], b: list[dict[str, str]], rel: float) -> bool:
    """Episode rows equal, numbers within ``rel`` of each other."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        for key in x:
            try:
                if not math.isclose(float(x[key]), float(y[key]), rel_tol=rel, abs_tol=rel):
                    return False
            except ValueError:
                if x[key] != y[key]:
                    return False
    return True


@pytest.mark.parametrize("algo", ["dqn", "dqn-noreplay", "ddac", "td3", "sac"])
def test_a_batched_agent_learns_alone_what_it_learns_in_a_batch(tmp_path, algo):
    """Agents of a batch share no number: seed 1 in a batch of three runs the episodes
    it runs alone (the discrete agents exactly; the continuous ones over their first
    episode within 1e-4: a batched matrix product may round its last bit by the batch
    size, and a chaotic system that learns grows that); and its model is an SB3 model
    the reference path loads and drives."""

    def config(seed: int, name: str) -> TrainConfig:
        return TrainConfig(
            algo, "racetrack", tmp_path / name, seed=seed, steps=400, max_episode_steps=100,
            hp={} if algo == "dqn-noreplay" else {"learning_starts": 50}, curve_points=2,
        )  # fmt: skip

    train_batch([config(s, f"batch-{s}") for s in (0, 1, 2)])
    train_batch([config(1, "alone")])
    batch, alone = episode_rows(tmp_path / "batch-1"), episode_rows(tmp_path / "alone")
    if algo.startswith("dqn"):
        assert batch == alone
        assert read_curve(RunDir(tmp_path / "batch-1").curve) == read_curve(
            RunDir(tmp_path / "alone").curve
        )
    else:  # the first episode (learning from step 50 on), before rounding has grown
        assert len(batch) == len(alone) and _close(batch[:1], alone[:1], 1e-4)
    from lkbench.run.evaluation import evaluate
    from lkbench.run.train import load_run

    _cfg, agent, env = load_run(tmp_path / "alone")
    assert evaluate(env, agent, episodes=1)["episodes"] == 1
    env.close()


@pytest.mark.parametrize("algo", ["dqn", "ddac"])
def test_stored_transitions_keep_their_own_states(algo):
    """The env's observation buffer is overwritten every step: a learner that kept a
    view of it would store every transition with the next state twice (and learn
    nothing); each stored state must be the one observed."""
    from lkbench.agents.builtin import BUILTINS
    from lkbench.fast.learners import batch_learner
    from lkbench.task.features import feature_set

    names = feature_set("lane").names
    params = BUILTINS[algo].hyperparameters("racetrack", {})
    learner = batch_learner(algo, names, params, [0, 1])
    buffer = np.zeros((2, len(names)), dtype=np.float32)  # one buffer, as FastVecEnv's
    learner.begin(buffer)
    for step in (1, 2, 3):
        learner.act(step, 100)
        buffer[:] = step  # the env writes the next observation into the same buffer
        learner.learn(buffer, np.zeros(2), np.zeros(2, bool), np.zeros(2, bool))
    memory = learner.memory
    stored, following = memory.obs[0, :3, 0].tolist(), memory.next[0, :3, 0].tolist()
    assert stored == [0.0, 1.0, 2.0] and following == [1.0, 2.0, 3.0]


@pytest.mark.parametrize("algo", ["dqn", "ddac"])
def test_training_leaves_the_process_with_ieee_subnormals(tmp_path, algo):
    """The learners flush subnormals to zero for speed, a flag of the CPU's global
    state: after training, the rest of the process must compute with subnormals again
    (hypothesis, for one, refuses to run without them)."""
    train_batch(
        [TrainConfig(algo, "racetrack", tmp_path / "run", seed=0, steps=120,
                     max_episode_steps=60, hp={"learning_starts": 20}, curve_points=1)]
    )  # fmt: skip
    smallest_normal = np.finfo(np.float64).tiny
    assert np.float64(smallest_normal) / 2 > 0
    assert torch.tensor([1e-40]).mul(1.0).item() > 0


def test_a_batched_sac_agent_exports_the_policy_it_learned(tmp_path):
    """The SB3 SAC model a batched agent becomes acts as the batch's actor: tanh of its
    mean, for every observation of an episode."""
    from lkbench.agents.builtin import BUILTINS
    from lkbench.fast.env import FastEnv
    from lkbench.fast.learners import batch_learner
    from lkbench.task.features import feature_set

    names = feature_set("lane").names
    params = BUILTINS["sac"].hyperparameters("racetrack", {"learning_starts": 20})
    learner = batch_learner("sac", names, params, [3, 4])
    env = FastEnv("racetrack", max_steps=80)
    obs, _ = env.reset(seed=0)
    learner.begin(np.stack([obs, obs]))
    for step in range(1, 60):
        learner.act(step, 60)
        learner.learn(np.stack([obs, obs]), np.ones(2), np.zeros(2, bool), np.zeros(2, bool))
    agent = learner.agent(1, env)
    with torch.no_grad():
        mu = learner.actor(torch.tensor(np.stack([obs, obs]))[:, None])[1, 0, :3]
    expected = (torch.tanh(mu).numpy() + 1.0) / 2.0 * (np.array([1, 1, 1]) - [-1, 0, 0]) + [
        -1,
        0,
        0,
    ]
    np.testing.assert_allclose(agent.act(obs), expected, atol=1e-5)


def test_a_batch_on_a_track_set_learns_what_the_reference_rotation_learns(tmp_path, monkeypatch):
    """Three generated tracks in rotation, a grip band, two seeds under two schemes:
    every env of the batch drives its own rotation (episodes end at different steps, so
    the envs are on different tracks at once) at its own grips, and each run's
    episodes, curve (at the scenario's grip) and table equal the reference trainer's
    TrackRotation of the same configuration, to the last bit."""
    monkeypatch.setenv("LKBENCH_CACHE", str(tmp_path / "cache"))

    def make_config(t: str, s: int) -> TrainConfig:
        out = tmp_path / f"fast-{t}-{s}"
        return TrainConfig("qlearn", "gen-easy[1000:1003]", out, termination=t, seed=s,
                           steps=1200, max_episode_steps=150, curve_points=2,
                           grip_band=(0.8, 1.0))  # fmt: skip

    configs = [make_config(t, s) for t in ("none", "out-of-track") for s in (0, 1)]
    train_batch(configs)
    tracks_driven = set()
    for config in configs:
        reference = dataclasses.replace(config, out=tmp_path / f"ref-{config.out.name}")
        train(reference)
        rows = episode_rows(config.out)
        assert rows == episode_rows(reference.out) and len(rows) >= 8
        assert read_curve(RunDir(config.out).curve) == read_curve(RunDir(reference.out).curve)
        tables = [np.load(c.out / "qlearn.npz")["weights"] for c in (config, reference)]
        assert np.array_equal(*tables)
        summary = read_json(RunDir(config.out).summary)
        assert summary["scenario"] == "gen-easy[1000:1003]"
        tracks_driven.add(tuple(r["distance_m"] for r in rows[:3]))
    assert len(tracks_driven) > 1  # the runs differ: not one run copied four times


class _Killed(Exception):
    """Stands for the kill that ends a batch mid-training."""


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["qlearn", "dqn-noreplay", "td3", "sac"])
def test_a_killed_batch_resumes_from_its_checkpoint_as_if_never_stopped(tmp_path, algo):
    """A batch of two seeds, checkpointed every step, killed at step 250 of 400 and run
    again with resume: its episodes (but their wall times), curves and saved agents
    are the uninterrupted batch's, and config.json says where it resumed. The replay
    learners start learning at step 100, so the kill stops them mid-learning (with the
    benchmark's 1,000 they would not have learned before it), and their replay memory
    of 300 transitions wraps around after the resume (a small memory also keeps the
    checkpoint, written at every step, small)."""
    from lkbench.run.batch_state import checkpoint_path

    hp: dict[str, float] = dict(TINY_HYPERPARAMETERS[algo])
    if algo in ("td3", "sac"):
        hp["buffer_size"] = 300

    def configs(name: str) -> list[TrainConfig]:
        return [
            TrainConfig(algo, "racetrack", tmp_path / f"{name}-{s}", termination="out-of-track",
                        seed=s, steps=400, max_episode_steps=120, curve_points=3, hp=dict(hp))
            for s in (0, 1)
        ]  # fmt: skip

    def kill_at(step: int, _convergences) -> None:
        if step == 250:
            raise _Killed

    whole, killed = configs("whole"), configs("killed")
    train_batch(whole)
    with pytest.raises(_Killed):
        train_batch(killed, on_step=kill_at, checkpoint_every_s=0.0)
    assert checkpoint_path(killed[0].out).is_file()
    train_batch(killed, resume=True, checkpoint_every_s=0.0)
    assert not checkpoint_path(killed[0].out).exists()  # removed when the batch finished

    def without_wall_time(out):
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in episode_rows(out)]

    for a, b in zip(whole, killed, strict=True):
        assert without_wall_time(a.out) == without_wall_time(b.out)
        assert read_curve(RunDir(a.out).curve) == read_curve(RunDir(b.out).curve)
        assert read_json(RunDir(b.out).config)["resumed"][0]["at_step"] == 249
        saved = sorted(p.name for p in a.out.iterdir() if p.suffix in (".zip", ".npz"))
        assert saved
        for name in saved:
            assert _model_bytes(a.out / name) == _model_bytes(b.out / name), name


def _model_bytes(path):
    """A saved agent's learned numbers: a Q-table's file, an SB3 zip's policy weights
    (its other entries carry their write time)."""
    import zipfile

    if path.suffix == ".npz":
        return {k: v.tobytes() for k, v in np.load(path).items()}
    with zipfile.ZipFile(path) as archive:
        return archive.read("policy.pth")
