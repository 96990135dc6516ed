# Tuning (issue: one default reward for every agent), second round, after the reward
# sweep (tune-reward) and two findings: a spin-out trap of per-step penalties (agents
# learned to end their episodes by turning horizontal: penalised-end charges an end)
# and tile-coded Q-learning stuck driving slowly (zero initial values are pessimistic
# when driving pays: initial_q 10 is optimistic). The paper's criterion, 10 laps in
# one training episode of at most 2,500 steps, on racetrack. Tuning seeds 0-4 only: no
# number from this suite is reported as a result.
description: rewards penalised vs penalised-end, Q-learning's initial values, tuning seeds 0-4, learned = 10 laps
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: [penalised, penalised-end]
steps: {qlearn: 150000, dqn: 60000, ddac: 60000}
hyperparameters:
  qlearn: [{initial_q: 0}, {initial_q: 10}]
max_episode_steps: 2500
learned_laps: 10
eval_episodes: 2
