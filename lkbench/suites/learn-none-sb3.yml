# learn-none for the two agents that are not the paper's: Stable-Baselines3's TD3 and
# SAC (untuned: their YAML defaults), at DDAC's budget, under the same check: scheme
# none, the default reward, 10 laps in one training episode, held-out seeds 200-204.
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: do TD3 and SAC reach 10 laps? scheme none, racetrack and sumo-oval, held-out seeds 200-204
algorithms: [td3, sac]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [200, 201, 202, 203, 204]
reward: penalised
learned_laps: 10
eval_episodes: 3
