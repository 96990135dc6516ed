# Tuning (issue: agents that learn the paper's criterion), DQN without replay's budget on
# sumo-oval under the rules of env ids -v3. tune-noreplay-v3 (200,000 steps) picked
# learning rate 3e-3 by its rule (8 of its 10 cells at 10 laps, 1e-3: 6), which brought
# racetrack to 10 laps on 5 of 5 tuning seeds but sumo-oval on 3 of 5. On sumo-oval the
# first lap came late, after 37,000-167,000 steps (a car that leaves the road drives on,
# off it, to the end of the 4,000-step episode: mean |trackPos| up to 59 in an episode),
# and later episodes swung between 0 and 19 laps: more episodes, more chances. Twice the
# budget, with the same absolute exploration schedule (epsilon decays over the first
# 60,000 steps: exploration_fraction 0.15 of 400,000 = 0.3 of 200,000), so that only the
# budget changes: if training is deterministic, each cell's first 200,000 steps are its
# tune-noreplay-v3 cell's (check it on episodes.csv), and racetrack's 5 of 5 carry over
# to the longer budget.
# The pick, fixed before the results: 400,000 steps become DQN without replay's budget
# in every learn suite if they bring at least 4 of the 5 seeds to 10 laps.
description: DQN without replay on sumo-oval, 400k steps (same exploration schedule), tuning seeds 0-4, learned = 10 laps
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {dqn-noreplay: 400000}
hyperparameters:
  dqn-noreplay: {exploration_fraction: 0.15}
learned_laps: 10
eval_episodes: 3
