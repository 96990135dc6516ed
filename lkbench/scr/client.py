"""A Python SCR client, written from the championship manual: for tests and for users
who want lkbench's drivers (or their own) to speak the protocol.

    from lkbench.agents.scripted import SIMPLE_DRIVER_BEAMS_DEG, SimpleDriver
    from lkbench.scr.client import SCRClient, drive

    driver = SimpleDriver()
    with SCRClient(port=3001, beams_deg=SIMPLE_DRIVER_BEAMS_DEG) as client:
        episodes = drive(client, lambda state: driver.act(None, state))

The client does what the manual's C++ and Java kits do: it sends its identification
once a second until ``***identified***`` comes back, then answers every state with an
action; ``***restart***`` makes it identify again, ``***shutdown***`` ends the race.
"""

from __future__ import annotations

import socket
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from lkbench.scr.protocol import (
    CLIENT_ID,
    IDENTIFIED,
    RESTART,
    SHUTDOWN,
    decode,
    format_action,
    parse_fields,
)
from lkbench.task.sensors import SCRState
from lkbench.world.spec import DEFAULT_BEAMS_DEG

#: Receive timeouts in a row after which :func:`drive` gives the server up.
SILENT_TIMEOUTS = 10
#: A policy over the protocol: an SCR state -> (steer, accel, brake).
StatePolicy = Callable[[SCRState], Sequence[float]]


class SCRClientError(RuntimeError):
    """The server did not answer as the protocol says."""


def state_of(fields: dict[str, tuple[float, ...]]) -> SCRState:
    """A state message's fields as an SCRState (laps are not in the protocol: 0)."""
    one = {name: values[0] for name, values in fields.items() if len(values) == 1}
    return SCRState(
        angle=one["angle"],
        trackPos=one["trackPos"],
        speedX=one["speedX"],
        speedY=one["speedY"],
        track=np.asarray(fields["track"]),
        opponents=np.asarray(fields["opponents"]),
        distFromStart=one["distFromStart"],
        distRaced=one["distRaced"],
        laps=0,
        curLapTime=one["curLapTime"],
        lastLapTime=one["lastLapTime"],
        damage=one["damage"],
        gear=int(one["gear"]),
        rpm=one["rpm"],
        wheelSpinVel=np.asarray(fields["wheelSpinVel"]),
        racePos=int(one["racePos"]),
    )


class SCRClient:
    """One car's UDP connection to an SCR server."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 3001,
        beams_deg: Sequence[float] = DEFAULT_BEAMS_DEG,
        client_id: str = CLIENT_ID,
        timeout_s: float = 1.0,
    ) -> None:
        self.server = (host, port)
        self.beams_deg = tuple(beams_deg)
        self.client_id = client_id
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.settimeout(timeout_s)

    def __enter__(self) -> SCRClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._socket.close()

    def identify(self, attempts: int = 10) -> None:
        """Send the identification until the server answers ``***identified***``."""
        angles = " ".join(f"{a:g}" for a in self.beams_deg)
        message = f"{self.client_id}(init {angles})".encode("ascii")
        for _ in range(attempts):
            self._socket.sendto(message, self.server)
            try:
                if self._receive() == IDENTIFIED:
                    return
            except TimeoutError:
                continue
        raise SCRClientError(f"no ***identified*** from {self.server} in {attempts} attempts")

    def receive(self) -> SCRState | bytes:
        """The next state, or a control string (``RESTART``, ``SHUTDOWN``, ...)."""
        datagram = self._receive()
        if datagram.startswith(b"***"):
            return datagram
        return state_of(parse_fields(decode(datagram)))

    def act(self, steer: float, accel: float, brake: float, meta: bool = False) -> None:
        self._socket.sendto(format_action(steer, accel, brake, meta=meta), self.server)

    def _receive(self) -> bytes:
        while True:
            datagram, sender = self._socket.recvfrom(65536)
            if sender == self.server:
                return datagram


@dataclass
class EpisodeLog:
    """What the client saw of one episode."""

    steps: int = 0
    distance_raced: float = 0.0
    max_abs_track_pos: float = 0.0
    end: str = ""
    """``restart`` or ``shutdown`` (how the server answered its end)."""
    states: list[SCRState] = field(default_factory=list, repr=False)


def drive(
    client: SCRClient,
    policy: StatePolicy,
    restart_after: int | None = None,
    keep_states: bool = False,
) -> list[EpisodeLog]:
    """Race until ``***shutdown***``: identify, answer every state with ``policy``'s
    action, identify again after ``***restart***``. ``restart_after`` steps into the
    first episode, ask for a restart (``meta 1``), as gym_torcs does to end an episode.
    """
    episodes = [EpisodeLog()]
    client.identify()
    silent = 0
    while True:
        try:
            message = client.receive()
        except TimeoutError:  # as the manual's kits do: wait on, up to a point
            silent += 1
            if silent == SILENT_TIMEOUTS:
                raise SCRClientError(f"no message from {client.server}: gave up") from None
            continue
        silent = 0
        if message == IDENTIFIED:  # a repeated identification was answered again
            continue
        episode = episodes[-1]
        if message in (RESTART, SHUTDOWN):
            episode.end = "restart" if message == RESTART else "shutdown"
            if message == SHUTDOWN:
                return episodes
            episodes.append(EpisodeLog())
            client.identify()
            continue
        if not isinstance(message, SCRState):
            raise SCRClientError(f"unexpected message from the server: {message[:40]!r}")
        episode.distance_raced = message.distRaced
        episode.max_abs_track_pos = max(episode.max_abs_track_pos, abs(message.trackPos))
        if keep_states:
            episode.states.append(message)
        if restart_after is not None and len(episodes) == 1 and episode.steps == restart_after:
            client.act(0.0, 0.0, 0.0, meta=True)
            continue
        steer, accel, brake = policy(message)
        client.act(float(steer), float(accel), float(brake))
        episode.steps += 1
