"""The fast path: lkbench's own half of the simulation (the ego, its SCR sensors over a
Track, rewards, termination schemes, IDM opponents) compiled and batched over envs, so
that many independent envs step in one call. The reference path (highway-env and SUMO
through their own APIs) stays the ground truth; ``docs/fast-path.md`` compares them."""
