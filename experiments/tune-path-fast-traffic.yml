# tune-path-fast run again on the fast path with highway-env's traffic (its IDM
# vehicles with MOBIL and its collision response on highway-env's roads, 380200c9):
# the same cells but for the code. Its twin is still tune-path-reference; the comparison
# shows whether the port brings the fast path's results on highway-env's tracks
# nearer the reference path's (docs/fast-path.md, "highway-env's traffic").
description: the fast path with highway-env's traffic (380200c9), learn-none's settings on racetrack, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, ddac]
terminations: [none]
scenarios: [racetrack]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
path: fast
