# Issue "agents that learn the paper's criterion", confirmed on held-out seeds: the
# paper's four agents under scheme none, with the default reward (penalised) and the
# tuned defaults, on one highway-env and one SUMO scenario; learned = 10 laps in one
# training episode of at most the scenario's episode (racetrack 3,000 steps = 600 s,
# sumo-oval 4,000 = 800 s). Its first run, on held-out seeds 100-104 under the rules of
# lkbench/*-v2 (a horizontal turn ended the episode off the track too; sumo-oval's
# episodes lasted 600 s), found the two faults that -v3 fixes; its records stay
# committed (results/learn-none, cell ids suite.json no longer lists). The check of
# the fixed rules uses seeds nobody had looked at: 200-204. Budgets above the
# tuning runs' steps to converge (their IQM: Q-learning 38k, DQN 30k, DDAC 22k; DQN
# without replay converged in about half of the tuning runs within 60k). TD3 and SAC
# are in learn-none-sb3. DQN without replay was out until its settings were tuned again
# under the -v3 rules (tune-rules: 0 of its 10 tuning cells at 10 laps under the old
# settings, where the other three agents' settings held: 29 of their 30; its four
# cells of seeds 200-201 under the old settings stay committed). It is back with the
# settings the tuning suites chose by their written rules: learning rate 3e-3
# (tune-noreplay-v3) and 400,000 steps with the exploration schedule of 0.3 of 200,000
# (tune-noreplay-budget: 4 of 5 tuning seeds on sumo-oval at 10 laps within 400,000).
# Every cell trains its whole budget, as the other agents' cells here did.
# Budgets and settings: the benchmark's own (lkbench/hyperparams/*.yml, which `lkbench
# train` uses too); a test checks that this suite overrides none of them.
description: do the agents reach 10 laps? scheme none, racetrack and sumo-oval, held-out seeds 200-204
reported: true
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [200, 201, 202, 203, 204]
reward: penalised
learned_laps: 10
eval_episodes: 3
