# Tuning (issue: agents that learn the paper's criterion), DQN without replay under the
# rules of env ids -v3. tune-rules: at its 100,000-step budget and learning rate 3e-3
# (both chosen under -v2) it reached 10 laps on none of its tuning seeds; on racetrack
# its best episodes made up to 6 laps and then it forgot them, on sumo-oval it never
# completed a lap (full-length episodes, mostly off the road). A spun-off car no longer
# ends its episode, so 100,000 steps hold 30-50 episodes. Twice the budget, at the
# current rate and at the slower 1e-3 (steadier without replay or target network?).
# Scheme none, the default reward, both tracks of learn-none, tuning seeds 0-4 only.
# The pick, fixed before the results (session 6): the learning rate with more of its 10
# cells at 10 laps; on a tie, the higher mean evaluation laps over its 10 cells. The
# 200,000-step budget then becomes DQN without replay's in every learn suite, under all
# four schemes (one budget per algorithm: censoring at the budget is then the same
# across schemes, which claim c compares).
# Outcome: 3e-3 (8 of 10 against 6), but sumo-oval reached 10 laps on 3 of 5 seeds only,
# so the 200,000 steps did not go into the learn suites: tune-noreplay-budget tries 400,000.
description: DQN without replay under the v3 rules, learning rate 3e-3 vs 1e-3 at 200k steps, tuning seeds 0-4, learned = 10 laps
algorithms: [dqn-noreplay]
terminations: [none]
scenarios: [racetrack, sumo-oval]
seeds: [0, 1, 2, 3, 4]
reward: penalised
steps: {dqn-noreplay: 200000}
hyperparameters:
  dqn-noreplay: [{learning_rate: 0.003}, {learning_rate: 0.001}]
learned_laps: 10
eval_episodes: 3
