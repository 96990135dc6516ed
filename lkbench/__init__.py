"""lkbench: a lane-keeping benchmark for deep RL, after El Sallab et al. (2016).

Importing lkbench registers one gymnasium id per bundled scenario,
``lkbench/<Scenario>-v3`` (e.g. ``lkbench/Racetrack-v3``); registering twice is safe.
"""

from __future__ import annotations

__version__ = "0.2.0"

#: Version suffix of every registered id; bump on any change of dynamics,
#: reward or observation.
ENV_VERSION = 3
# v1: SCR's clockwise sensors; v2: default reward penalised; v3: turning horizontal
# ends an episode only on the track, sumo-oval's episodes last 4,000 steps


def env_id(scenario_name: str) -> str:
    """The gymnasium id of a bundled scenario: racetrack-large -> lkbench/RacetrackLarge-v3."""
    camel = "".join(part.capitalize() for part in scenario_name.split("-"))
    return f"lkbench/{camel}-v{ENV_VERSION}"


def register_envs() -> list[str]:
    """Register every bundled scenario with gymnasium; return the ids."""
    import gymnasium as gym
    from gymnasium.envs.registration import WrapperSpec

    from lkbench.scenario import bundled_names

    # No max_episode_steps: the env's own step limit (max_steps, the scenario's by
    # default) names its cause; TimeLimitCause names it for gymnasium's TimeLimit too.
    cause = WrapperSpec("TimeLimitCause", "lkbench.env:TimeLimitCause", {})
    ids = []
    for name in bundled_names():
        eid = env_id(name)
        if eid not in gym.registry:
            gym.register(
                id=eid,
                entry_point="lkbench.env:LaneKeepingEnv",
                kwargs={"scenario": name},
                additional_wrappers=(cause,),
            )
        ids.append(eid)
    return ids


register_envs()
