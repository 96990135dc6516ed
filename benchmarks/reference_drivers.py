"""The two scripted reference drivers on every bundled scenario: laps and off-track share.

    python benchmarks/reference_drivers.py [--steps 3000] [--model dynamic|kinematic]

Prints a Markdown table (the README's): laps in one episode of ``--steps`` steps under
the ``none`` scheme, the share of steps off the track, mean |trackPos| and contacts.
``centerline`` reads the track's curvature; ``scr-simple`` (the SCR championship's
example driver) reads SCR sensors only, with its own beam angles.
"""

from __future__ import annotations

import argparse

from lkbench.agents.scripted import scripted_policy
from lkbench.scenario import bundled_names
from lkbench.task.env import LaneKeepingEnv
from lkbench.testing import run_scripted

DRIVERS = ("centerline", "scr-simple")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--model", default="dynamic", choices=("dynamic", "kinematic"))
    args = parser.parse_args()
    print("| scenario | driver | laps | off track | mean \\|trackPos\\| | contacts |")
    print("|---|---|---|---|---|---|")
    for name in bundled_names():
        for driver in DRIVERS:
            env = LaneKeepingEnv(
                name,
                max_steps=args.steps,
                beams_deg=scripted_policy(driver).beams_deg,
                vehicle_model=args.model,
            )
            s = run_scripted(env, driver).summary
            env.close()
            print(
                f"| {name} | {driver} | {s['laps']} | {s['off_track_share']:.1%} | "
                f"{s['mean_abs_track_pos']:.3f} | {s['collisions']:.0f} |"
            )


if __name__ == "__main__":
    main()
