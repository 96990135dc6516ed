"""Gymnasium ids of the bundled scenarios: ``lkbench/<Scenario>-v<ENV_VERSION>``."""

from __future__ import annotations

from lkbench.core.version import ENV_VERSION
from lkbench.scenario import bundled_names


def env_id(scenario_name: str) -> str:
    """The gymnasium id of a bundled scenario: racetrack-large -> lkbench/RacetrackLarge-v3."""
    camel = "".join(part.capitalize() for part in scenario_name.split("-"))
    return f"lkbench/{camel}-v{ENV_VERSION}"


def register_envs() -> list[str]:
    """Register every bundled scenario with gymnasium; return the ids."""
    import gymnasium as gym
    from gymnasium.envs.registration import WrapperSpec

    # No max_episode_steps: the env's own step limit (max_steps, the scenario's by
    # default) names its cause; TimeLimitCause names it for gymnasium's TimeLimit too.
    cause = WrapperSpec("TimeLimitCause", "lkbench.task.env:TimeLimitCause", {})
    ids = []
    for name in bundled_names():
        eid = env_id(name)
        if eid not in gym.registry:
            gym.register(
                id=eid,
                entry_point="lkbench.task.env:LaneKeepingEnv",
                kwargs={"scenario": name},
                additional_wrappers=(cause,),
            )
        ids.append(eid)
    return ids
