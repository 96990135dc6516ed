# Issue 26's equivalence of the two paths, on tuning seeds, for the generalization
# suite's track sets: its six agents, budgets and settings on its middle set (10
# generated medium tracks in a fixed rotation, grip drawn from 0.8-1.0, 800-step
# episodes, learned = a lap), scored on its 50 held-out tracks, on the fast path.
# Its twin (tune-path-reference-tracks) is the same suite on the other path; their
# distributions of episodes and steps to converge, of evaluation laps and off-track
# share are compared with the leaderboard's statistics (leaderboards/equivalence.md,
# docs/fast-path.md). Generated tracks have no opponents, so the two paths' envs are
# the same; what can differ is the learners' random streams.
description: the fast path, the generalization suite's agents on 10 generated tracks, tuning seeds 0-4 (fast vs reference)
algorithms: [qlearn, dqn, dqn-noreplay, ddac, td3, sac]
terminations: [none]
scenarios: ["gen-medium[1000:1010]"]
test_tracks: "gen-medium[0:50]"
seeds: [0, 1, 2, 3, 4]
reward: penalised
grip_band: [0.8, 1.0]
test_grip_band: [0.6, 0.7]
max_episode_steps: 800
learned_laps: 1
eval_episodes: 3
path: fast
