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
# are in learn-none-sb3. DQN without replay is out until its settings are tuned again
# under the -v3 rules (tune-rules: 0 of its 10 tuning cells at 10 laps, where the other
# three agents' settings held: 29 of their 30; tune-noreplay-v3, tune-noreplay-budget);
# its four cells of seeds 200-201 under the old settings stay committed.
description: do the agents reach 10 laps? scheme none, racetrack and sumo-oval, held-out seeds 200-204
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [200, 201, 202, 203, 204]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
