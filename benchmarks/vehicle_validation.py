"""The vehicle models' validation numbers (docs/user-guide.md, "Vehicle model"):
skidpad, step steer against the linear model, brake in a turn, straight line, and
what speedY and the wheel speeds do over a centerline lap.

    python benchmarks/vehicle_validation.py
"""

from __future__ import annotations

import warnings

import numpy as np

from lkbench.agents.scripted import make_policy
from lkbench.task.env import LaneKeepingEnv
from lkbench.world import manoeuvres as mv
from lkbench.world.dynamics import G, VehicleParams


def lap_spread(name: str) -> str:
    """speedY and the rear-minus-front wheel speed over one centerline episode."""
    env = LaneKeepingEnv(name, termination="none", max_steps=1000)
    driver = make_policy("centerline", env.track, env.scenario.vehicle, 0)
    obs, info = env.reset(seed=0)
    speed_y, spin = [], []
    for _ in range(env.max_steps):
        obs, _, terminated, truncated, info = env.step(driver.act(obs, info["scr"]))
        st = info["scr"]
        speed_y.append(st.speedY)
        spin.append(st.wheelSpinVel[2] - st.wheelSpinVel[0])
        if terminated or truncated:
            break
    env.close()
    y, w = np.array(speed_y), np.array(spin)
    return (
        f"{name}: speedY std {y.std():.2f} km/h, range {y.min():+.2f} .. {y.max():+.2f}; "
        f"rear - front wheel speed std {w.std():.2f} rad/s, range {w.min():+.2f} .. "
        f"{w.max():+.2f}"
    )


def main() -> None:
    warnings.filterwarnings("ignore")
    dynamic, kinematic = VehicleParams(), VehicleParams(model="kinematic")
    print("skidpad (constant radius, rising speed): max lateral acceleration / (mu g)")
    for grip, radius in ((1.0, 50.0), (1.0, 30.0), (1.0, 100.0), (0.7, 50.0), (1.3, 50.0)):
        r = mv.skidpad(VehicleParams(grip=grip), radius=radius)
        print(f"  mu {grip}, R {radius:.0f} m: {r.max_lateral_accel / (grip * G):.3f} "
              f"at {r.speed_at_max:.1f} m/s")  # fmt: skip
    k = mv.skidpad(kinematic)
    print(f"  kinematic model, mu 1, R 50 m: {k.max_lateral_accel / G:.3f}")
    print("step steer (steer 0.01), dynamic model against its linear single-track model")
    for speed in (20.0, 30.0, 40.0):
        d, lin = mv.step_steer(dynamic, speed, 0.01), mv.linear_step_steer(dynamic, speed, 0.01)
        print(f"  {speed:.0f} m/s: yaw rate {d.steady:.4f} (linear {lin.steady:.4f}) rad/s, "
              f"overshoot {d.overshoot:.1%} ({lin.overshoot:.1%}), settling "
              f"{d.settling_s:.2f} s ({lin.settling_s:.2f} s)")  # fmt: skip
    print("brake in a turn (R 50 m, steering held): max body slip, peak yaw rate / path's")
    for lateral_g, brake in ((0.8, 0.1), (0.8, 0.4), (0.8, 1.0), (0.9, 0.3)):
        b = mv.brake_in_turn(dynamic, brake, lateral_g=lateral_g)
        print(f"  {lateral_g} g, brake {brake}: {b.max_body_slip_deg:.1f} deg, "
              f"{b.yaw_gain:.2f}{', spun' if b.spun else ''}")  # fmt: skip
    for label, params in (("dynamic", dynamic), ("kinematic", kinematic)):
        s = mv.straight_line(params)
        print(f"straight line, {label}: 0-100 km/h {s.zero_to_100_s:.2f} s, "
              f"100-0 km/h {s.braking_100_to_0_m:.1f} m")  # fmt: skip
    print("a centerline episode of 1,000 steps (dynamic model)")
    for name in ("racetrack", "sumo-oval"):
        print("  " + lap_spread(name))


if __name__ == "__main__":
    main()
