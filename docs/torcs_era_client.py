"""A TORCS-era SCR client that knows nothing of lkbench: the standard library only.

It talks to the server the way snakeoil (the Python client gym_torcs is built on)
and the manual's C++ kit do: the identification ``SCR(init ...)`` once a second until
``***identified***``, the state parsed by splitting on ``)(``, the action written as
snakeoil writes it (all seven fields, five focus angles), ``meta 1`` to end an
episode, identification again after ``***restart***``, exit on ``***shutdown***``.
It drives with the championship's SimpleDriver logic (steering from angle and
trackPos, a target speed from the beams at -5, 0 and +5 degrees).

    lkbench scr-server racetrack --episodes 2 &
    python docs/torcs_era_client.py --port 3001 --restart-after 400

It prints one line per episode: steps, distance raced (m), the largest |trackPos|.
"""

import argparse
import math
import socket

BEAMS = "-90 -75 -60 -45 -30 -20 -15 -10 -5 0 5 10 15 20 30 45 60 75 90"


def parse(text):
    """snakeoil's parser: '(name v ...)(name v ...)' -> {name: [floats]}."""
    fields = {}
    for part in text.strip().lstrip("(").rstrip(")").split(")("):
        words = part.split(" ")
        fields[words[0]] = [float(w) for w in words[1:]]
    return fields


def simple_driver(s):
    """The SCR manual's SimpleDriver (its C++ and Java kits), without gears and ABS."""
    angle, pos, speed = s["angle"][0], s["trackPos"][0], s["speedX"][0]
    target_angle = angle - pos * 0.5
    lock = 0.366519
    steer = target_angle / (lock * (speed - 80.0)) if speed > 80.0 else target_angle / lock
    steer = max(-1.0, min(1.0, steer))
    if not -1.0 < pos < 1.0:
        return steer, 0.3, 0.0
    track = s["track"]
    right, centre, left = track[10], track[9], track[8]
    if centre > 70.0 or (centre >= right and centre >= left):
        target = 150.0
    else:
        side = right if right > left else left
        h, b = centre * 0.08716, side - centre * 0.99619
        target = 150.0 * (centre * (b * b / (h * h + b * b)) / 70.0)
    pedal = 2.0 / (1.0 + math.exp(max(-50.0, min(50.0, speed - target)))) - 1.0
    return steer, max(0.0, pedal), max(0.0, -pedal)


def action(steer, accel, brake, meta=0):
    """snakeoil's action string: every field, focus as five angles."""
    values = {"accel": accel, "brake": brake, "clutch": 0, "gear": 1, "steer": steer}
    out = "".join(f"({k} {v:.3f})" for k, v in values.items())
    return (out + f"(focus -90 -45 0 45 90)(meta {meta})").encode()


def identify(sock, server):
    while True:
        sock.sendto(f"SCR(init {BEAMS})".encode(), server)
        try:
            if b"***identified***" in sock.recv(1000):
                return
        except TimeoutError:
            continue


def main():
    parser = argparse.ArgumentParser(description="A TORCS-era SCR client (stdlib only).")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=3001)
    parser.add_argument("--restart-after", type=int, default=0, help="meta 1 after N steps")
    args = parser.parse_args()
    server = (args.host, args.port)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(1.0)
    identify(sock, server)
    episode, steps, raced, worst = 0, 0, 0.0, 0.0
    while True:
        try:
            data = sock.recv(1000).decode()
        except TimeoutError:
            continue
        if "***shutdown***" in data or "***restart***" in data:
            print(f"episode {episode}: {steps} steps, {raced:.0f} m, max |trackPos| {worst:.3f}")
            if "***shutdown***" in data:
                return
            episode, steps, raced, worst = episode + 1, 0, 0.0, 0.0
            identify(sock, server)
            continue
        state = parse(data)
        raced, worst = state["distRaced"][0], max(worst, abs(state["trackPos"][0]))
        if episode == 0 and steps == args.restart_after > 0:
            sock.sendto(action(0.0, 0.0, 0.0, meta=1), server)
            continue
        sock.sendto(action(*simple_driver(state)), server)
        steps += 1


if __name__ == "__main__":
    main()
