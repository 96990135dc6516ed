# Every algorithm under the four schemes on one highway-env and one SUMO track, 5
# held-out seeds, the algorithms' own budgets (their YAML files). A few hours on 2
# cores; resumable. Criterion as the quick suite: 3 laps in an episode of 1,000 steps.
description: every algorithm x 4 schemes on racetrack and sumo-oval, 5 held-out seeds, learned = 3 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac, td3, sac]
terminations: [none, out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack, sumo-oval]
seeds: [100, 101, 102, 103, 104]
reward: penalised
max_episode_steps: 1000
learned_laps: 3
eval_episodes: 3
