# Tuning (issue: one default reward for every agent): the paper's four agents under
# each candidate reward, scheme none, the paper's criterion (10 laps in one training
# episode of at most 2,500 steps = 500 s) on racetrack. Tuning seeds 0-4 only: no
# number from this suite is reported as a result.
description: reward sweep on tuning seeds 0-4 (progress, centering, penalised), learned = 10 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: [progress, centering, penalised]
steps: {qlearn: 150000, dqn: 60000, dqn-noreplay: 60000, ddac: 60000}
max_episode_steps: 2500
learned_laps: 10
eval_episodes: 2
