# The design's comparison in about a quarter of an hour on 2 cores: the paper's four
# agents under its four termination schemes on one highway-env track, 2 held-out
# seeds. Quick criterion: 3 laps (about 1,080 m) in one training episode of at most
# 1,000 steps (200 s); budgets below the YAML defaults so that it fits.
description: the paper's agents x its 4 schemes on racetrack, 2 held-out seeds, learned = 3 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none, out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101]
reward: penalised
steps: {qlearn: 40000, dqn: 20000, dqn-noreplay: 20000, ddac: 20000}
max_episode_steps: 1000
learned_laps: 3
eval_episodes: 2
