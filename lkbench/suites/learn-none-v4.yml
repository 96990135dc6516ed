# learn-none again under env rules -v4: the dynamic single-track car (tyre slip, load
# transfer, spins, wheel spin) of lkbench 0.3.0. Everything else is learn-none's (the
# same agents, budgets, settings, scenarios and held-out seeds 200-204): nothing was
# tuned under the new physics, so the seeds are still unseen for it, and each cell
# compares with its -v3 twin in learn-none. The bar of the held-out check: each paper
# agent at 10 laps in at least 4 of 5 seeds on racetrack (highway-env) and sumo-oval
# (SUMO).
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: do the agents reach 10 laps on the dynamic car (-v4)? scheme none, racetrack and sumo-oval, held-out seeds 200-204
reported: true
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [200, 201, 202, 203, 204]
reward: penalised
learned_laps: 10
eval_episodes: 3
