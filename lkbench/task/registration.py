"""Gymnasium ids of the bundled scenarios: ``lkbench/<Scenario>-v<ENV_VERSION>``."""

from __future__ import annotations

from lkbench.core.version import ENV_VERSION, LEGACY_ENV_VERSIONS
from lkbench.scenario import bundled_names


def env_id(scenario_name: str, version: int = ENV_VERSION) -> str:
    """The gymnasium id of a bundled scenario: racetrack-large -> lkbench/RacetrackLarge-v4."""
    camel = "".join(part.capitalize() for part in scenario_name.split("-"))
    return f"lkbench/{camel}-v{version}"


def register_envs() -> list[str]:
    """Register every bundled scenario with gymnasium, at the current version and at
    the legacy ones (their keyword arguments: -v3 is the kinematic model); return the
    current ids."""
    import gymnasium as gym
    from gymnasium.envs.registration import WrapperSpec

    # No max_episode_steps: the env's own step limit (max_steps, the scenario's by
    # default) names its cause; TimeLimitCause names it for gymnasium's TimeLimit too.
    cause = WrapperSpec("TimeLimitCause", "lkbench.task.env:TimeLimitCause", {})
    versions = {ENV_VERSION: {}, **LEGACY_ENV_VERSIONS}
    ids = []
    for name in bundled_names():
        for version, kwargs in versions.items():
            eid = env_id(name, version)
            if eid not in gym.registry:
                gym.register(
                    id=eid,
                    entry_point="lkbench.task.env:LaneKeepingEnv",
                    kwargs={"scenario": name, **kwargs},
                    additional_wrappers=(cause,),
                )
        ids.append(env_id(name))
    return ids
