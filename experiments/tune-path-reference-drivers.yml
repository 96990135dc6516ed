# Issue 26's equivalence of the two paths for every bundled scenario: no learning
# agent, only the suite's reference cells, the scripted drivers (centerline,
# scr-simple) through the one evaluation (scheme none, the fixed seeds, the
# scenario's episode cap), on the reference path. Its twin is the same suite on the other
# path; leaderboards/equivalence.md sets the drivers' evaluations side by side with
# the stated tolerances (docs/fast-path.md, "Equivalence").
description: the scripted drivers on every bundled scenario, the reference path (fast vs reference)
algorithms: []
terminations: [none]
scenarios: [hairpin, lane-keeping, paper-track, paper-track-sumo, racetrack, racetrack-large, racetrack-oval, sumo-circuit, sumo-oval]
seeds: [0]
eval_episodes: 3
path: reference
