# Tuning (issue: agents that learn the paper's criterion): the tuned settings under the
# rules of env ids -v3. Every setting so far was tuned under -v2, where a horizontal
# turn off the road ended the episode; under -v3 a car that spins off the road drives
# on, so failed episodes are long and a step budget holds fewer of them. Do the paper's
# four agents still reach 10 laps at the learn suites' budgets? Scheme none, the default
# reward, both tracks of learn-none, tuning seeds 0-4 only.
description: the paper's agents under the v3 rules, racetrack and sumo-oval, tuning seeds 0-4, learned = 10 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {qlearn: 150000, dqn: 80000, dqn-noreplay: 100000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
