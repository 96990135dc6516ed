# tune-path-fast-paper run again on the fast path with highway-env's traffic (its IDM
# vehicles with MOBIL and its collision response on highway-env's roads, 380200c9):
# the same cells but for the code. Its twin is still tune-path-reference-paper; the comparison
# shows whether the port brings the fast path's results on highway-env's tracks
# nearer the reference path's (docs/fast-path.md, "highway-env's traffic").
# paper-track-sumo's cells compute what tune-path-fast-paper's did (SUMO's traffic is
# unchanged): a check that the port changed nothing there.
description: the fast path with highway-env's traffic (380200c9), Q-learning, DQN and DDAC on paper-track and paper-track-sumo, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [paper-track, paper-track-sumo]
seeds: [0, 1, 2, 3, 4]
reward: penalised
learned_laps: 10
eval_episodes: 3
path: fast
