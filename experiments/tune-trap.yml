# Tuning (issue: agents that learn the paper's criterion): the spin-out trap. In the
# held-out check learn-none, DDAC under penalised ended its episodes by turning
# horizontal (scheme none's only end) within about 20 steps on 4 of its 10 cells, and
# never left; penalised-end charges -100 for a step that ends an episode. tune-agents
# compared the two rewards on racetrack at 60,000 steps; this compares them on
# sumo-oval, for the paper's four agents, at the learn suites' budgets. Tuning seeds
# 0-4 only; the rule stays the one of "Choosing the reward" (most (agent, seed) pairs
# at 10 laps), applied to both tracks' tuning runs together.
description: penalised vs penalised-end on sumo-oval, the paper's agents, tuning seeds 0-4, learned = 10 laps
algorithms: [qlearn, dqn, dqn-noreplay, ddac]
terminations: [none]
scenarios: [sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: [penalised, penalised-end]
steps: {qlearn: 150000, dqn: 80000, dqn-noreplay: 100000, ddac: 80000}
learned_laps: 10
eval_episodes: 3
