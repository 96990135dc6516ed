"""SCR server speed: env steps per second through the UDP protocol on loopback, beside
the same env stepped in-process, in one run.

The SCR championship's example driver (SimpleDriver) drives both: in-process it calls
``env.step`` directly; over the protocol, ``lkbench scr-server`` runs in its own process
(lockstep) and this process is the client (``lkbench.scr_client``: parsing the state
string, writing the action), as a TORCS-era Python client would be. TORCS's SCR server
is bound to real time: 50 ticks a second.

    python benchmarks/scr_server_speed.py [--steps 5000] [--scenario racetrack]
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import time

from lkbench.drivers import SIMPLE_DRIVER_BEAMS_DEG, SimpleDriver
from lkbench.env import LaneKeepingEnv
from lkbench.scenario import load as load_scenario
from lkbench.scr_client import SCRClient

TORCS_TICKS_PER_S = 50


def in_process(scenario: str, steps: int) -> float:
    env = LaneKeepingEnv(scenario, max_steps=steps, beams_deg=SIMPLE_DRIVER_BEAMS_DEG)
    driver = SimpleDriver()
    obs, info = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(driver.act(obs, info["scr"]))
        if terminated or truncated:
            obs, info = env.reset(seed=0)
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def through_the_protocol(scenario: str, steps: int) -> float:
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "lkbench",
            "scr-server",
            scenario,
            "--port",
            "0",
            "--max-steps",
            str(steps + 1),
            "--episodes",
            "1",
        ],
        stderr=subprocess.PIPE,
        text=True,
    )
    port = int(re.search(r":(\d+) ", server.stderr.readline()).group(1))
    driver = SimpleDriver()
    with SCRClient(port=port, beams_deg=SIMPLE_DRIVER_BEAMS_DEG) as client:
        client.identify()
        state = client.receive()
        start = time.perf_counter()
        for _ in range(steps):
            steer, accel, brake = driver.act(None, state)
            client.act(float(steer), float(accel), float(brake))
            state = client.receive()
        elapsed = time.perf_counter() - start
        client.act(0.0, 0.0, 0.0)  # the last step: the server shuts down
    server.communicate(timeout=30)
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--scenario", default="racetrack")
    args = parser.parse_args()
    direct = in_process(args.scenario, args.steps)
    udp = through_the_protocol(args.scenario, args.steps)
    step_s = load_scenario(args.scenario).episode.policy_dt
    print(f"{args.scenario}, {args.steps} steps of SimpleDriver ({step_s * 1000:.0f} ms each)")
    print("| what | steps/s | against in-process | simulated s per wall s |")
    print("|---|---|---|---|")
    print(f"| in-process env | {direct:,.0f} | 1 | {direct * step_s:,.0f} |")
    print(
        f"| lkbench scr-server over UDP, Python client | {udp:,.0f} | {udp / direct:.2f}x "
        f"| {udp * step_s:,.0f} |"
    )
    print(f"| TORCS's SCR server (real time) | {TORCS_TICKS_PER_S} | | 1 |")


if __name__ == "__main__":
    main()
