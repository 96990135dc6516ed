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
import socket
import threading
import time
from dataclasses import dataclass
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
from lkbench.task.env import LaneKeepingEnv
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


class SCRServer:
    """Serve one scenario to one client at a time; :meth:`serve` runs the races."""

    def __init__(self, config: ServerConfig) -> None:
        """Check the scenario and the scheme (a bad one fails here, before any client
        comes), bind, then warm up behind the socket; InputError if either fails."""
        self.config = config
        self._scenario = scenario_io.load(config.scenario)
        termination_scheme(config.termination)
        self._env: LaneKeepingEnv | None = None
        # Bound first: a client started with the server is identified from the first
        # moment (its first state waits for the warm-up).
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._socket.bind((config.host, config.port))
        except OSError as err:
            self._socket.close()
            raise InputError(
                f"cannot listen on udp://{config.host}:{config.port}: {err.strerror or err}"
            ) from None
        # The warm-up, in the background: building the env and its first reset load the
        # ray-casting kernel and start the simulator (one to four seconds), which a
        # client waiting for ***identified*** would take for a lost server.
        self._warm_error: BaseException | None = None
        self._warming = threading.Thread(target=self._warm_up, name="scr-warm-up", daemon=True)
        self._warming.start()
        self._client: Address | None = None
        self.stopped = False
        self.ends: list[EpisodeEnd] = []

    def _warm_up(self) -> None:
        try:
            self._build_env(DEFAULT_BEAMS_DEG).reset(seed=self.config.seed)
        except BaseException as err:  # handed to the first use of the env
            self._warm_error = err

    @property
    def address(self) -> Address:
        """Where the server listens (the real port when asked for port 0)."""
        return self._socket.getsockname()

    def serve(self) -> list[EpisodeEnd]:
        """Run episodes until ``config.episodes`` are done or :attr:`stopped` is set."""
        while not self.stopped:
            identified = self._await_identification()
            if identified is None:
                break
            self._client, beams = identified
            end = self._race(beams, episode=len(self.ends))
            self.ends.append(end)
            last = self.stopped or 0 < self.config.episodes <= len(self.ends)
            log.info("episode %d ended: %s after %d steps", end.episode, end.cause, end.steps)
            if end.cause != "timeout":
                self._send(SHUTDOWN if last else RESTART)
            self._client = None
            if last:
                break
        return self.ends

    def close(self) -> None:
        """Tell a racing client the race is over; release the socket and the simulator."""
        if self._client is not None:
            self._send(SHUTDOWN)
            self._client = None
        self._socket.close()
        self._warming.join()
        if self._env is not None:
            self._env.close()
            self._env = None

    # --- receiving ------------------------------------------------------------------

    def _receive(self, timeout_s: float) -> tuple[bytes, Address] | None:
        self._socket.settimeout(max(1e-4, timeout_s))
        try:
            return self._socket.recvfrom(_RECEIVE_BYTES)
        except TimeoutError:
            return None
        except OSError as err:  # e.g. an ICMP error for an earlier datagram
            log.warning("receive failed: %s", err)
            return None

    def _await_identification(self) -> tuple[Address, tuple[float, ...]] | None:
        while not self.stopped:
            received = self._receive(_POLL_S)
            if received is None:
                continue
            datagram, sender = received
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
            log.info("%s:%d identified as %s", *sender, identification.client_id)
            self._socket.sendto(IDENTIFIED, sender)
            return sender, identification.beams
        return None

    # --- racing ---------------------------------------------------------------------

    def _race(self, beams: tuple[float, ...], episode: int) -> EpisodeEnd:
        """One episode with the identified client: the countdown, then the race."""
        env = self._env_for(beams)
        _obs, info = env.reset(seed=self.config.seed + episode)
        period = env.scenario.episode.policy_dt
        held = [
            dataclasses.replace(info["scr"], curLapTime=t)
            for t in countdown_times(self.config.countdown_s, period)
        ]
        held.append(info["scr"])  # the race's first state
        state: SCRState = held.pop(0)
        self._send(format_state(state))
        last_action = Action()
        steps = 0
        heard = time.monotonic()
        tick = heard + period
        while not self.stopped:
            now = time.monotonic()
            if self.config.realtime and now >= tick:  # SCR: a late client's action repeats
                tick += period
                if held:  # the countdown: the car stands, the clock runs
                    state = held.pop(0)
                    self._send(format_state(state))
                    continue
                ended, state = self._step(env, last_action)
                steps += 1
                if ended:
                    self._await_next_message()
                    return EpisodeEnd(episode, ended, steps)
                continue
            if now - heard >= self.config.timeout_s:
                log.warning("client silent for %.1f s: episode ended", self.config.timeout_s)
                return EpisodeEnd(episode, "timeout", steps)
            wait = heard + self.config.timeout_s - now
            if self.config.realtime:
                wait = min(wait, tick - now)
            received = self._receive(wait)
            if received is None:
                continue
            datagram, sender = received
            if sender != self._client:
                racing = self._client or ("nobody", 0)
                log.warning("%s:%d: refused: %s:%d is racing", *sender, *racing)
                continue
            heard = time.monotonic()
            action = self._action_of(datagram, state)
            if action is None:
                continue
            if action.meta:
                return EpisodeEnd(episode, "meta", steps)
            if self.config.realtime:
                last_action = action
                continue
            if held:  # the countdown: the car stands, the clock runs
                state = held.pop(0)
                self._send(format_state(state))
                continue
            ended, state = self._step(env, action)
            steps += 1
            if ended:
                self._await_next_message()
                return EpisodeEnd(episode, ended, steps)
        return EpisodeEnd(episode, "stopped", steps)

    def _await_next_message(self) -> None:
        """After the state that ended the episode, the client's next message (its
        action for that state, or its own ``meta 1``): ``***restart***`` then comes with
        that exchange, as TORCS's does, and the client's own termination checks have run
        on the state that caused the end. A client silent for the timeout: nothing."""
        deadline = time.monotonic() + self.config.timeout_s
        while not self.stopped:
            left = deadline - time.monotonic()
            if left <= 0.0:
                return
            received = self._receive(left)
            if received is not None and received[1] == self._client:
                return

    def _action_of(self, datagram: bytes, state: SCRState) -> Action | None:
        """The client's action, or None after logging why not (a bad message: the state
        is sent again, a lockstep client waits for one). An identification is answered
        with ``***identified***`` alone: its first answer may have been late, and a
        second state would keep a lockstep client one step behind for the episode."""
        try:
            text = decode(datagram)
            if parse_init(text, self.config.client_id) is not None:
                self._send(IDENTIFIED)
                return None
            action = parse_action(text)
        except ProtocolError as err:
            log.warning("ignored a message: %s", err)
            if not self.config.realtime:
                self._send(format_state(state))
            return None
        if action.clipped:
            log.warning("clipped %s into their ranges", ", ".join(action.clipped))
        return action

    def _step(self, env: LaneKeepingEnv, action: Action) -> tuple[str | None, SCRState]:
        """Step the env and send the state, the last one of an episode too (TORCS sends
        every state: a client's own checks must see the car horizontal or off the
        track); the episode's end cause, None while it goes on (in ``client`` mode the
        scheme's ends are the client's to see, and only the step limit ends it)."""
        controls = np.array([action.steer, action.accel, action.brake], dtype=np.float32)
        _obs, _reward, terminated, truncated, info = env.step(controls)
        state = info["scr"]
        self._send(format_state(state))
        if truncated or (terminated and self.config.episode_ends == "server"):
            return info["termination"], state
        return None, state

    def _send(self, message: bytes) -> None:
        if self._client is None:
            return
        try:
            self._socket.sendto(message, self._client)
        except OSError as err:
            log.warning("send to %s:%d failed: %s", *self._client, err)

    def _env_for(self, beams: tuple[float, ...]) -> LaneKeepingEnv:
        """The env the warm-up built (waiting for it, and raising what it raised); a
        client's own beam angles only change its adapter, so that the first state
        follows the identification at once."""
        self._warming.join()
        if self._warm_error is not None:
            raise self._warm_error
        env = self._build_env(beams)
        if env.adapter.beams_deg != beams:
            env.set_beams(beams)
        return env

    def _build_env(self, beams: tuple[float, ...]) -> LaneKeepingEnv:
        """The env, built once."""
        if self._env is None:
            client_ends = self.config.episode_ends == "client"
            self._env = LaneKeepingEnv(
                self._scenario,
                termination=self.config.termination,
                max_steps=self.config.max_steps or (UNLIMITED_STEPS if client_ends else None),
                noisy=self.config.noisy,
                beams_deg=beams,
            )
        return self._env
