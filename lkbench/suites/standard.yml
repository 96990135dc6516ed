# The benchmark's headline: every algorithm under the paper's four termination schemes
# on racetrack, 5 held-out seeds, the paper's criterion (10 laps in one training episode
# of at most the scenario's 3,000 steps), reward penalised and the learn suites' budgets.
# Its cells for the paper's four agents are the same experiments (same ids) as the
# racetrack cells of learn-none and learn-schemes: the harness copies the ones those
# suites finished instead of running them again.
description: every algorithm x 4 schemes on racetrack, held-out seeds 100-104, learned = 10 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac, td3, sac]
terminations: [none, out-of-track, stuck, out-of-track+stuck]
scenarios: [racetrack]
seeds: [100, 101, 102, 103, 104]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, dqn-noreplay: 100000, ddac: 80000, td3: 80000, sac: 80000}
learned_laps: 10
eval_episodes: 3
