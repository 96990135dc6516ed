"""SCR server speed: env steps per second through the UDP protocol on loopback, beside
the same env stepped in-process, in one run.

The SCR championship's example driver (SimpleDriver) drives both: in-process it calls
``env.step`` directly; over the protocol, ``lkbench scr-server`` runs in its own process
(lockstep) and this process is the client (``lkbench.scr.client``: parsing the state
string, writing the action), as a TORCS-era Python client would be; then the same with
both processes pinned to one core; then a race of several cars (``--cars``, 3 by
default), one client per car, all in this process (each step: every car's action
sent, then every car's state read), beside the same race stepped in-process
(:class:`lkbench.task.race.RaceEnv`). A race's steps/s counts steps of the race (each
one a step of every car). TORCS's SCR server is bound to real time: 50 ticks a second.

    python benchmarks/scr_server_speed.py [--steps 5000] [--scenario racetrack] [--cars 3]
"""

from __future__ import annotations

import argparse
import os
import re
import socket
import subprocess
import sys
import time

from lkbench.agents.scripted import SIMPLE_DRIVER_BEAMS_DEG, SimpleDriver
from lkbench.scenario import load as load_scenario
from lkbench.scr.client import SCRClient
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.race import RaceEnv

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


def race_in_process(scenario: str, steps: int, cars: int) -> float:
    """Race steps per second of ``cars`` SimpleDrivers in the race env itself."""
    env = RaceEnv(scenario, cars=cars, max_steps=steps + 1, beams_deg=SIMPLE_DRIVER_BEAMS_DEG)
    drivers = [SimpleDriver() for _ in range(cars)]
    _, infos = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        actions = {a: drivers[k].act(None, infos[a]["scr"]) for k, a in enumerate(env.agents)}
        _, _, _, _, infos = env.step(actions)
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def through_the_protocol(scenario: str, steps: int, cars: int = 1) -> float:
    """Race steps per second of ``lkbench scr-server --cars N`` in lockstep, its N
    clients in this process."""
    server = subprocess.Popen(
        [
            sys.executable, "-m", "lkbench", "scr-server", scenario, "--port", "0",
            "--cars", str(cars), "--max-steps", str(steps + 1), "--episodes", "1",
            "--countdown", "0",
        ],
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    banner = server.stderr.readline()
    ports = [int(p) for p in re.search(r":([\d,]+) ", banner).group(1).split(",")]
    drivers = [SimpleDriver() for _ in range(cars)]
    clients = [SCRClient(port=port, beams_deg=SIMPLE_DRIVER_BEAMS_DEG) for port in ports]
    for client in clients:
        client.identify()
    states = [client.receive() for client in clients]
    start = time.perf_counter()
    for _ in range(steps):
        for client, driver, state in zip(clients, drivers, states, strict=True):
            steer, accel, brake = driver.act(None, state)
            client.act(float(steer), float(accel), float(brake))
        states = [client.receive() for client in clients]
    elapsed = time.perf_counter() - start
    for client in clients:
        client.act(0.0, 0.0, 0.0)  # the last step: the server shuts down
    server.communicate(timeout=30)
    for client in clients:
        client.close()
    return steps / elapsed


def udp_round_trip_us(trips: int = 5000) -> float:
    """A 500-byte datagram there and back between this process and a forked echo, in
    microseconds: the floor under one lockstep step of the protocol."""
    echo = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    echo.bind(("127.0.0.1", 0))
    if os.fork() == 0:  # the echo
        while (datagram := echo.recvfrom(65536))[0] != b"stop":
            echo.sendto(*datagram)
        os._exit(0)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    message, address = b"x" * 500, echo.getsockname()
    start = time.perf_counter()
    for _ in range(trips):
        sender.sendto(message, address)
        sender.recv(65536)
    elapsed = time.perf_counter() - start
    sender.sendto(b"stop", address)
    os.wait()
    return elapsed / trips * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--cars", type=int, default=3)
    args = parser.parse_args()
    direct = in_process(args.scenario, args.steps)
    udp = through_the_protocol(args.scenario, args.steps)
    race_direct = race_in_process(args.scenario, args.steps, args.cars)
    race_udp = through_the_protocol(args.scenario, args.steps, args.cars)
    trip = udp_round_trip_us()
    # Lockstep: client and server never run at once. On one core, each hands over to
    # the other directly instead of waking an idle core (tens of microseconds on a VM).
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})  # the server process inherits it
    one_core = through_the_protocol(args.scenario, args.steps)
    trip_one_core = udp_round_trip_us()
    os.sched_setaffinity(0, cores)
    step_s = load_scenario(args.scenario).episode.policy_dt
    print(f"{args.scenario}, {args.steps} steps of SimpleDriver ({step_s * 1000:.0f} ms each)")
    print("| what | steps/s | against in-process | simulated s per wall s |")
    print("|---|---|---|---|")
    print(f"| in-process env | {direct:,.0f} | 1 | {direct * step_s:,.0f} |")
    for what, speed in (("", udp), (", both on one core", one_core)):
        print(
            f"| lkbench scr-server over UDP, Python client{what} | {speed:,.0f} | "
            f"{speed / direct:.2f}x | {speed * step_s:,.0f} |"
        )
    print(f"| race of {args.cars} cars, in-process race env | {race_direct:,.0f} | "
          f"{race_direct / direct:.2f}x | {race_direct * step_s:,.0f} |")  # fmt: skip
    print(f"| race of {args.cars} cars, scr-server --cars {args.cars} over UDP | "
          f"{race_udp:,.0f} | {race_udp / direct:.2f}x | {race_udp * step_s:,.0f} |")  # fmt: skip
    print(f"| TORCS's SCR server (real time) | {TORCS_TICKS_PER_S} | | 1 |")
    print(
        f"UDP round trip of 500 bytes between two processes: {trip:.0f} us, "
        f"{trip_one_core:.0f} us on one core"
    )


if __name__ == "__main__":
    main()
