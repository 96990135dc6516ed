"""An SCR championship server over UDP: TORCS-era clients drive an lkbench scenario.

One car per server, as one SCR server port serves one car; several servers on
consecutive ports run independent races. The protocol (see :mod:`lkbench.scr.protocol`):
a client identifies (``SCR(init ...)``, answered ``***identified***``), then gets a
state and answers an action every step; ``meta 1`` ends the episode. An episode also
ends when the termination scheme or the step limit ends it, or when the client has
said nothing for ``timeout_s`` (it vanished). After an episode the server sends
``***restart***`` (the client identifies again, as after TORCS restarts a race), or
``***shutdown***`` after the last of ``episodes``.

Timing. TORCS ticks every 20 ms of simulated time and a client acts every tick;
lkbench's env step is the scenario's policy period (200 ms on the bundled scenarios,
5 Hz: one lkbench step stands for 10 TORCS ticks; a scenario with policyFrequency 50
steps exactly as TORCS). By default the server is in lockstep: it steps when an action
arrives, as fast as the client goes. ``realtime`` reproduces SCR's timing instead: a
step every policy period of wall time, with the client's last action repeated when
the next one is late, as the SCR server does.

The start. TORCS's race engine starts its clock 2 s before the race
(``currentTime = -2.0`` in raceinit.cpp's ReRaceStart) and calls the robots from
-1.0 s on (``_reLastRobTime = -1.0``, then every RCM_MAX_DT_ROBOTS = 0.02 s in
raceengine.cpp's ReOneStep): an SCR client's first states carry a negative
``curLapTime`` (-0.98, -0.96, ...) while its car stands on the grid. The server does
the same (``countdown_s``, 1 s by default): states from -0.98 s on, a policy period
apart, with the car held where the episode starts and the client's actions read and
not applied; then the race. A derivative controller that divides by the time between
two states (pytocl's) never sees two equal times.

Hostile input. The server binds to 127.0.0.1 unless told otherwise. A malformed,
truncated, oversized, non-ASCII or out-of-range message costs one log line (an
out-of-range value is clipped, anything else is ignored and the current state sent
again, so that a lockstep client is not left waiting); a datagram from another
address while a client is racing is refused with a log line and no answer.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import select
import socket
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.core.errors import InputError
from lkbench.scr.protocol import (
    IDENTIFIED,
    RESTART,
    SHUTDOWN,
    Action,
    ProtocolError,
    decode,
    format_state,
    parse_action,
    parse_init,
)
from lkbench.task.race import MAX_CARS, RaceEnv, agent_name
from lkbench.task.sensors import SCRState
from lkbench.task.termination import termination as termination_scheme
from lkbench.world.spec import DEFAULT_BEAMS_DEG

log = logging.getLogger(__name__)
#: Who ends an episode (``ServerConfig.episode_ends``).
EPISODE_ENDS = ("server", "client")
#: The step limit of an episode only the client ends (no --max-steps): never reached.
UNLIMITED_STEPS = 10**12
#: How often a waiting server looks at its stop flag (seconds).
_POLL_S = 0.5
#: The receive buffer: the largest UDP datagram, so that nothing is cut unseen.
_RECEIVE_BYTES = 65536

Address = tuple[str, int]


@dataclass(frozen=True)
class ServerConfig:
    """What ``lkbench scr-server`` is asked to serve."""

    scenario: str | Path
    host: str = "127.0.0.1"
    port: int = 3001
    termination: str = "none"
    max_steps: int | None = None
    """Steps per episode (default: the scenario's)."""
    episodes: int = 0
    """Episodes before ``***shutdown***``; 0 serves until stopped."""
    noisy: bool = False
    realtime: bool = False
    timeout_s: float = 10.0
    """Silence (seconds) after which a racing client counts as gone."""
    seed: int = 0
    """Episode k is reset with seed + k: the same client sees the same races."""
    cars: int = 1
    """Cars racing on the track, one client each on consecutive ports from ``port``."""
    client_id: str | None = None
    """The id a client must identify with; None: any that starts with SCR (TORCS)."""
    countdown_s: float = 1.0
    """Seconds of TORCS's start countdown the client sees before the race (see the
    module docstring); 0: the race starts with the first state."""
    episode_ends: str = "server"
    """``server``: the termination scheme and the step limit end an episode (its last
    state is sent, ``***restart***`` answers the client's next message); ``client``:
    only the client's ``meta 1`` does, and ``--max-steps`` if given (as TORCS, for
    clients that run their own termination checks)."""

    def __post_init__(self) -> None:
        if not 1 <= self.cars <= MAX_CARS:
            raise InputError(f"cars: 1 to {MAX_CARS} (TORCS's SCR races), not {self.cars}")
        if self.port and self.port + self.cars - 1 > 65535:
            raise InputError(f"ports {self.port} to {self.port + self.cars - 1}: past 65535")
        if not 0.0 <= self.countdown_s <= 10.0:
            raise InputError(f"countdown: 0 to 10 seconds, not {self.countdown_s}")
        if self.episode_ends not in EPISODE_ENDS:
            raise InputError(
                f"episode ends: {' or '.join(EPISODE_ENDS)}, not {self.episode_ends!r}"
            )


@dataclass(frozen=True)
class EpisodeEnd:
    """How one episode ended: ``meta`` (the client restarted), ``timeout`` (the client
    vanished), or the env's cause (a termination scheme's, or ``time-limit``)."""

    episode: int
    cause: str
    steps: int


#: TORCS calls its robots every 20 ms (RCM_MAX_DT_ROBOTS), from 1 s before the start.
TORCS_ROBOT_DT_S = 0.02


def countdown_times(countdown_s: float, period: float) -> list[float]:
    """The ``curLapTime`` of the states before the race: TORCS's first robot call at
    ``-countdown_s + 0.02`` (-0.98 s), then one every policy period while negative."""
    if countdown_s <= 0.0:
        return []
    first = -countdown_s + TORCS_ROBOT_DT_S
    count = math.ceil((-first) / period - 1e-9)
    return [round(first + k * period, 6) for k in range(count)]


def _where(address: Address | None) -> str:
    return "nobody" if address is None else f"{address[0]}:{address[1]}"


@dataclass(eq=False)
class Seat:
    """One car of the race: its port, its client and where its exchange stands."""

    car: int
    socket: socket.socket
    client: Address | None = None
    beams: tuple[float, ...] = DEFAULT_BEAMS_DEG
    held: list[SCRState] = field(default_factory=list)
    """The countdown's states still to send (the race's first state last)."""
    state: SCRState | None = None
    """The state the client was last sent."""
    action: Action | None = None
    """Lockstep: its action for ``state``, waiting for the other cars' ones."""
    last_action: Action = field(default_factory=Action)
    heard: float = 0.0
    racing: bool = False

    @property
    def agent(self) -> str:
        return agent_name(self.car)

    def send(self, message: bytes) -> None:
        if self.client is None:
            return
        try:
            self.socket.sendto(message, self.client)
        except OSError as err:
            log.warning("car %d: send to %s:%d failed: %s", self.car, *self.client, err)


class SCRServer:
    """Serve one scenario to ``cars`` clients, one port each, racing on one track;
    :meth:`serve` runs the races."""

    def __init__(self, config: ServerConfig) -> None:
        """Check the scenario and the scheme (a bad one fails here, before any client
        comes), bind every car's port, then warm up behind the sockets; InputError if
        any of it fails."""
        self.config = config
        self._scenario = scenario_io.load(config.scenario)
        termination_scheme(config.termination)
        if config.cars > 1 and self._scenario.backend != "highway":
            raise InputError(
                f"{self._scenario.name}: --cars {config.cars} races on highway-env "
                f"scenarios only for now (this one is {self._scenario.backend}'s)"
            )
        self._env: RaceEnv | None = None
        # Bound first: a client started with the server is identified from the first
        # moment (its first state waits for the warm-up).
        self.seats = [Seat(k, self._bind(k)) for k in range(config.cars)]
        # The warm-up, in the background: building the env and its first reset load the
        # ray-casting kernel and start the simulator (one to four seconds), which a
        # client waiting for ***identified*** would take for a lost server.
        self._warm_error: BaseException | None = None
        self._warming = threading.Thread(target=self._warm_up, name="scr-warm-up", daemon=True)
        self._warming.start()
        self.stopped = False
        self.ends: list[EpisodeEnd] = []

    def _bind(self, car: int) -> socket.socket:
        """Car ``car``'s socket on the port after car ``car - 1``'s (any port for 0)."""
        port = self.config.port + car if self.config.port else 0
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((self.config.host, port))
        except OSError as err:
            sock.close()
            for seat in getattr(self, "seats", []):
                seat.socket.close()
            raise InputError(
                f"cannot listen on udp://{self.config.host}:{port}: {err.strerror or err}"
            ) from None
        sock.setblocking(False)
        return sock

    def _warm_up(self) -> None:
        try:
            self._build_env().reset(seed=self.config.seed)
        except BaseException as err:  # handed to the first use of the env
            self._warm_error = err

    @property
    def address(self) -> Address:
        """Where car 0's client connects (the real port when asked for port 0)."""
        return self.seats[0].socket.getsockname()

    @property
    def addresses(self) -> list[Address]:
        """Where each car's client connects, car 0 first."""
        return [seat.socket.getsockname() for seat in self.seats]

    @property
    def where(self) -> str:
        """``host:port`` of car 0, then the other cars' ports: ``127.0.0.1:3001,3002``."""
        host = self.address[0]
        return f"{host}:" + ",".join(str(port) for _, port in self.addresses)

    def serve(self) -> list[EpisodeEnd]:
        """Run races until ``config.episodes`` are done or :attr:`stopped` is set."""
        while not self.stopped:
            if not self._await_identifications():
                break
            end = self._race(episode=len(self.ends))
            self.ends.append(end)
            last = self.stopped or 0 < self.config.episodes <= len(self.ends)
            log.info("episode %d ended: %s after %d steps", end.episode, end.cause, end.steps)
            for seat in self.seats:
                if seat.racing:  # a client that vanished is sent nothing
                    seat.send(SHUTDOWN if last else RESTART)
                seat.client, seat.racing = None, False
            if last:
                break
        return self.ends

    def close(self) -> None:
        """Tell racing clients the race is over; release the sockets and the simulator."""
        for seat in self.seats:
            if seat.client is not None:
                seat.send(SHUTDOWN)
                seat.client = None
            seat.socket.close()
        self._warming.join()
        if self._env is not None:
            self._env.close()
            self._env = None

    # --- receiving ------------------------------------------------------------------

    def _receive(self, seats: list[Seat], timeout_s: float) -> tuple[Seat, bytes, Address] | None:
        """The first datagram that arrives on one of these seats' ports, within the
        timeout (None: nothing came)."""
        try:
            ready, _, _ = select.select([s.socket for s in seats], [], [], max(1e-4, timeout_s))
        except (OSError, ValueError) as err:  # a socket closed under us
            log.warning("receive failed: %s", err)
            return None
        for seat in seats:
            if seat.socket in ready:
                try:
                    datagram, sender = seat.socket.recvfrom(_RECEIVE_BYTES)
                except BlockingIOError:
                    continue
                except OSError as err:  # e.g. an ICMP error for an earlier datagram
                    log.warning("receive failed: %s", err)
                    continue
                return seat, datagram, sender
        return None

    def _await_identifications(self) -> bool:
        """Every car's client identified (TORCS starts a race once all its cars are
        there); False when stopped first."""
        while not self.stopped and any(seat.client is None for seat in self.seats):
            received = self._receive(self.seats, _POLL_S)
            if received is None:
                continue
            seat, datagram, sender = received
            if seat.client is not None and sender != seat.client:
                log.warning("%s:%d: refused: %s has car %d", *sender, _where(seat.client), seat.car)
                continue
            try:
                identification = parse_init(decode(datagram), self.config.client_id)
            except ProtocolError as err:
                log.warning("%s:%d: refused identification: %s", *sender, err)
                continue
            if identification is None:
                log.warning(
                    "%s:%d: ignored a message before identification (expected %s(init ...))",
                    *sender,
                    self.config.client_id or "SCR...",
                )
                continue
            if seat.client is None:
                log.info("%s:%d identified as %s", *sender, identification.client_id)
            seat.client, seat.beams = sender, identification.beams
            seat.socket.sendto(IDENTIFIED, sender)
        return not self.stopped

    # --- racing ---------------------------------------------------------------------

    def _race(self, episode: int) -> EpisodeEnd:
        """One episode with every identified client: the countdown, then the race."""
        env = self._env_for([seat.beams for seat in self.seats])
        _obs, infos = env.reset(seed=self.config.seed + episode)
        period = env.scenario.episode.policy_dt
        times = countdown_times(self.config.countdown_s, period)
        now = time.monotonic()
        for seat in self.seats:
            start = infos[seat.agent]["scr"]
            seat.held = [dataclasses.replace(start, curLapTime=t) for t in times] + [start]
            seat.state = seat.held.pop(0)
            seat.action, seat.last_action = None, Action()
            seat.heard, seat.racing = now, True
            seat.send(format_state(seat.state))
        steps = 0
        tick = now + period
        while not self.stopped:
            racing = [seat for seat in self.seats if seat.racing]
            now = time.monotonic()
            if self.config.realtime and now >= tick:  # SCR: a late client's action repeats
                tick += period
                if any(seat.held for seat in racing):  # the countdown: the cars stand
                    for seat in racing:
                        self._send_held(seat)
                    continue
                ended = self._step(env, racing, [seat.last_action for seat in racing])
                steps += 1
                if ended:
                    self._await_next_messages()
                    return EpisodeEnd(episode, ended, steps)
                continue
            for seat in racing:
                if now - seat.heard >= self.config.timeout_s:
                    log.warning(
                        "car %d: client silent for %.1f s: it left the race",
                        seat.car,
                        self.config.timeout_s,
                    )
                    seat.racing = False
                    env.leave(seat.agent)
            racing = [seat for seat in racing if seat.racing]
            if not racing:
                return EpisodeEnd(episode, "timeout", steps)
            wait = min(seat.heard for seat in racing) + self.config.timeout_s - now
            if self.config.realtime:
                wait = min(wait, tick - now)
            received = self._receive(racing, wait)
            if received is None:
                continue
            seat, datagram, sender = received
            if sender != seat.client:
                log.warning("%s:%d: refused: %s is racing", *sender, _where(seat.client))
                continue
            seat.heard = time.monotonic()
            action = self._action_of(seat, datagram)
            if action is None:
                continue
            if action.meta:
                return EpisodeEnd(episode, "meta", steps)
            if self.config.realtime:
                seat.last_action = action
                continue
            if seat.held:  # the countdown: the car stands, the clock runs
                self._send_held(seat)
                continue
            seat.action = action
            if any(other.action is None for other in racing):
                continue  # lockstep: the race steps when every car has acted
            ended = self._step(env, racing, [other.action or Action() for other in racing])
            steps += 1
            for other in racing:
                other.action = None
            if ended:
                self._await_next_messages()
                return EpisodeEnd(episode, ended, steps)
        return EpisodeEnd(episode, "stopped", steps)

    @staticmethod
    def _send_held(seat: Seat) -> None:
        """The car's next countdown state, if it has one left."""
        if seat.held:
            seat.state = seat.held.pop(0)
            seat.send(format_state(seat.state))

    def _await_next_messages(self) -> None:
        """After the state that ended the episode, each racing client's next message
        (its action for that state, or its own ``meta 1``): ``***restart***`` then comes
        with that exchange, as TORCS's does, and the clients' own termination checks have
        run on the state that caused the end. A client silent for the timeout: nothing."""
        deadline = time.monotonic() + self.config.timeout_s
        waiting = [seat for seat in self.seats if seat.racing]
        while waiting and not self.stopped:
            left = deadline - time.monotonic()
            if left <= 0.0:
                return
            received = self._receive(waiting, left)
            if received is not None and received[2] == received[0].client:
                waiting.remove(received[0])

    def _action_of(self, seat: Seat, datagram: bytes) -> Action | None:
        """The client's action, or None after logging why not (a bad message: the state
        is sent again, a lockstep client waits for one). An identification is answered
        with ``***identified***`` alone: its first answer may have been late, and a
        second state would keep a lockstep client one step behind for the episode."""
        try:
            text = decode(datagram)
            if parse_init(text, self.config.client_id) is not None:
                seat.send(IDENTIFIED)
                return None
            action = parse_action(text)
        except ProtocolError as err:
            log.warning("ignored a message: %s", err)
            if not self.config.realtime and seat.state is not None:
                seat.send(format_state(seat.state))
            return None
        if action.clipped:
            log.warning("clipped %s into their ranges", ", ".join(action.clipped))
        return action

    def _step(self, env: RaceEnv, racing: list[Seat], actions: list[Action]) -> str | None:
        """Step the race and send every car its state, the last one of an episode too
        (TORCS sends every state: a client's own checks must see the car horizontal or
        off the track); the episode's end cause, None while it goes on (any car's end
        ends the race for all, as a TORCS race restarts for all; in ``client`` mode the
        scheme's ends are the clients' to see, and only the step limit ends it)."""
        controls = {
            seat.agent: np.array([a.steer, a.accel, a.brake], dtype=np.float32)
            for seat, a in zip(racing, actions, strict=True)
        }
        _obs, _rewards, terminations, truncations, infos = env.step(controls)
        for seat in racing:
            seat.state = infos[seat.agent]["scr"]
            seat.send(format_state(seat.state))
        server_ends = self.config.episode_ends == "server"
        for seat in racing:
            if truncations[seat.agent] or (terminations[seat.agent] and server_ends):
                return infos[seat.agent]["termination"]
        return None

    def _env_for(self, beams: list[tuple[float, ...]]) -> RaceEnv:
        """The env the warm-up built (waiting for it, and raising what it raised); a
        client's own beam angles only change its car's adapter, so that the first state
        follows the identification at once."""
        self._warming.join()
        if self._warm_error is not None:
            raise self._warm_error
        env = self._build_env()
        for car, angles in enumerate(beams):
            if env.adapters[car].beams_deg != angles:
                env.set_beams(car, angles)
        return env

    def _build_env(self) -> RaceEnv:
        """The race, built once."""
        if self._env is None:
            client_ends = self.config.episode_ends == "client"
            self._env = RaceEnv(
                self._scenario,
                cars=self.config.cars,
                termination=self.config.termination,
                max_steps=self.config.max_steps or (UNLIMITED_STEPS if client_ends else None),
                noisy=self.config.noisy,
                beams_deg=DEFAULT_BEAMS_DEG,
                leave_on_end=not client_ends,
            )
        return self._env
