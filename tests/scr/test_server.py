"""The SCR server over real UDP on loopback, driven by clients written from the manual."""

from __future__ import annotations

import itertools
import logging
import math
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lkbench.agents.scripted import SIMPLE_DRIVER_BEAMS_DEG, SimpleDriver
from lkbench.core.errors import InputError
from lkbench.scr.client import SCRClient, drive
from lkbench.scr.protocol import (
    IDENTIFIED,
    MAX_MESSAGE_BYTES,
    RESTART,
    SHUTDOWN,
    STATE_FIELDS,
    ProtocolError,
    decode,
    format_action,
    format_state,
    parse_action,
    parse_fields,
    parse_init,
)
from lkbench.scr.server import SCRServer, ServerConfig
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.sensors import SCRState
from lkbench.testing import interruptible, invoke
from lkbench.world.spec import DEFAULT_BEAMS_DEG

# --- the messages ----------------------------------------------------------------------


def _a_state() -> SCRState:
    env = LaneKeepingEnv("racetrack")
    _obs, info = env.reset(seed=0)
    env.close()
    return info["scr"]


def test_the_state_string_has_scr_s_fields_in_scr_s_order_with_lkbench_s_values():
    state = _a_state()
    text = format_state(state).decode()
    assert re.findall(r"\((\w+)", text) == list(STATE_FIELDS)
    fields = parse_fields(text)
    assert len(fields["track"]) == 19 and len(fields["opponents"]) == 36
    assert len(fields["wheelSpinVel"]) == 4 and len(fields["focus"]) == 5
    np.testing.assert_allclose(fields["track"], state.track, rtol=1e-5)
    np.testing.assert_allclose(fields["opponents"], state.opponents, rtol=1e-5)
    assert fields["trackPos"] == pytest.approx((state.trackPos,), rel=1e-5)
    assert fields["angle"] == pytest.approx((state.angle,), rel=1e-5, abs=1e-9)
    assert fields["fuel"] == (94.0,) and fields["racePos"] == (1.0,)
    assert fields["focus"] == (-1.0,) * 5


def test_the_state_string_carries_the_dynamic_car_s_wheel_speeds_and_lateral_speed():
    """Under power in a curve the rear wheels spin faster than the front ones and the car
    slides a little: the state string sends what the vehicle model has (TORCS-era
    traction control reads wheelSpinVel)."""
    env = LaneKeepingEnv("racetrack")
    _obs, info = env.reset(seed=0)
    for _ in range(15):
        _obs, _, _, _, info = env.step(np.array([0.3, 1.0, 0.0], dtype=np.float32))
    env.close()
    state = info["scr"]
    fields = parse_fields(format_state(state).decode())
    spin = fields["wheelSpinVel"]
    assert spin[2] > spin[0]  # rear-wheel drive under power
    np.testing.assert_allclose(spin, state.wheelSpinVel, rtol=1e-5)
    assert abs(fields["speedY"][0]) > 0.1
    assert fields["speedY"] == pytest.approx((state.speedY,), rel=1e-5)


def test_actions_are_parsed_in_any_order_missing_fields_zero_out_of_range_clipped():
    action = parse_action("(steer -0.25)(accel 0.5)")
    assert (action.steer, action.accel, action.brake, action.meta) == (-0.25, 0.5, 0.0, False)
    action = parse_action(format_action(2.0, 0.3, -1.0).decode())
    assert (action.steer, action.accel, action.brake) == (1.0, 0.3, 0.0)
    assert set(action.clipped) == {"steer", "brake"}
    assert parse_action("(meta 1)").meta
    # Ignored fields take any values: snakeoil sends five focus angles.
    snakeoil = "(accel 0.200)(brake 0)(clutch 0)(gear 1)(steer 0)(focus -90 -45 0 45 90)(meta 0)"
    assert parse_action(snakeoil).accel == 0.2


@pytest.mark.parametrize(
    "text",
    [
        "",
        "(steer)",
        "(steer 0.1 0.2)",
        "(steer abc)",
        "(steer nan)",
        "(steer inf)",
        "(wings 3)",
        "(steer 0.1",
        "steer 0.1",
        "(steer 0.1)junk",
    ],
)
def test_malformed_actions_are_protocol_errors(text):
    with pytest.raises(ProtocolError):
        parse_action(text)


def test_identification_defaults_and_checks_the_19_angles():
    assert parse_init("SCR").beams == DEFAULT_BEAMS_DEG
    assert parse_init("SCR(init)").beams == DEFAULT_BEAMS_DEG
    angles = tuple(float(a) for a in range(-45, 50, 5))
    assert parse_init("SCR(init " + " ".join(map(str, angles)) + ")").beams == angles
    assert parse_init("(steer 0)") is None
    assert parse_init("championship2011(init 0)") is None  # not an SCR id
    with pytest.raises(ProtocolError, match="19 rangefinders"):
        parse_init("SCR(init 0 10 20)")
    with pytest.raises(ProtocolError, match="outside"):
        parse_init("SCR(init " + " ".join(["500"] * 19) + ")")


@pytest.mark.parametrize(
    ("datagram", "client_id"),
    [
        (b"SCR-3001(init " + b" ".join([b"-90.0"] * 19) + b")", "SCR-3001"),  # pytocl's
        (b"SCRbot(init -90 -75 -60 -45 -30 -20 -15 -10 -5 0 5 10 15 20 30 45 60 75 90)",
         "SCRbot"),  # snakeoil's --id SCRbot
        (b"SCR(init -90.5 -80 -70 -60 -50 -40 -30 -20 -10 0 10 20 30 40 50 60 70 80 90)\0",
         "SCR"),  # float angles, a C client's terminating NUL
    ],
)  # fmt: skip
def test_any_id_that_starts_with_scr_identifies_as_in_torcs(datagram, client_id):
    """TORCS's server compares the first three characters of the identification."""
    identification = parse_init(decode(datagram))
    assert identification is not None and identification.client_id == client_id
    assert len(identification.beams) == 19
    assert parse_init(decode(datagram), client_id) == identification  # --id
    assert parse_init(decode(datagram), "SCRother") is None  # --id of another client


def test_oversized_and_non_ascii_datagrams_are_protocol_errors():
    with pytest.raises(ProtocolError, match="oversized"):
        decode(b"(" * (MAX_MESSAGE_BYTES + 1))
    with pytest.raises(ProtocolError, match="ASCII"):
        decode(b"(steer \xff\xfe)")
    assert decode(b"(steer 0)\0") == "(steer 0)"  # C clients' terminating NUL


# --- a server in this process ----------------------------------------------------------


class Running:
    """An SCRServer serving in a thread; ``stop`` ends it."""

    def __init__(self, **config) -> None:
        self.server = SCRServer(ServerConfig(port=0, **config))
        self.port = self.server.address[1]
        self.thread = threading.Thread(target=self.server.serve, daemon=True)
        self.thread.start()

    def stop(self) -> None:
        self.server.stopped = True
        self.thread.join(timeout=10)
        self.server.close()


@pytest.fixture
def serving(request) -> Iterator[Running]:
    # TORCS's countdown only where a test is about the start (the others drive at once)
    config = {
        "scenario": "racetrack", "max_steps": 100_000, "countdown_s": 0.0,
        **getattr(request, "param", {}),
    }  # fmt: skip
    running = Running(**config)
    yield running
    running.stop()


def _raw_client(port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(2.0)
    sock.connect(("127.0.0.1", port))
    return sock


def _identify(sock: socket.socket, attempts: int = 10) -> SCRState:
    """Identify as the manual's clients do: the message again until it is answered."""
    for _ in range(attempts):
        sock.send(b"SCR(init)")
        try:
            reply = sock.recv(65536)
        except TimeoutError:
            continue
        assert reply == IDENTIFIED, reply[:40]
        return _state(sock.recv(65536))
    raise AssertionError("not identified")


def _state(datagram: bytes) -> SCRState:
    from lkbench.scr.client import state_of

    return state_of(parse_fields(datagram.decode()))


@pytest.mark.slow
def test_a_repeated_identification_does_not_put_lockstep_one_step_behind(serving):
    """A client whose ***identified*** came late sends its init again: it is answered
    with ***identified*** alone, and every action is answered by the state it caused."""
    sock = _raw_client(serving.port)
    first = _identify(sock)
    sock.send(b"SCR(init)")  # again, as a client that did not see the answer in time
    assert sock.recv(65536) == IDENTIFIED
    times = [first.curLapTime]
    for _ in range(10):  # through the countdown into the race
        sock.send(b"(accel 1)(steer 0)")
        times.append(_state(sock.recv(65536)).curLapTime)
    assert all(b > a for a, b in itertools.pairwise(times))
    sock.settimeout(0.3)
    with pytest.raises(TimeoutError):  # no state left over: the client is not behind
        sock.recv(65536)


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"countdown_s": 1.0}], indirect=True)
def test_the_first_states_carry_torcs_s_countdown_with_the_car_on_the_grid(serving):
    """TORCS calls its robots from 1 s before the start (currentTime -0.98, ...): the
    first states have a negative curLapTime, the car stands whatever the client asks,
    and a derivative controller (pytocl's: it divides by the time between two states)
    never sees two equal times."""
    sock = _raw_client(serving.port)
    states = [_identify(sock)]
    for _ in range(8):
        sock.send(b"(accel 1)(steer 0.5)")
        states.append(_state(sock.recv(65536)))
    times = [s.curLapTime for s in states]
    assert times[:6] == pytest.approx([-0.98, -0.78, -0.58, -0.38, -0.18, 0.0])
    assert all(s.distRaced == 0.0 and s.speedX == 0.0 for s in states[:6])
    assert states[7].distRaced > 0.0  # the race has started
    previous, rates = None, []
    for state in states:  # pytocl's derivative term
        if previous is not None:
            rates.append(
                (state.trackPos - previous.trackPos) / (state.curLapTime - previous.curLapTime)
            )
        previous = state
    assert len(rates) == 8


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"countdown_s": 0.0}], indirect=True)
def test_no_countdown_starts_the_race_with_the_first_state(serving):
    first = _identify(_raw_client(serving.port))
    assert first.curLapTime == 0.0


@pytest.mark.slow
def test_a_client_s_own_beam_angles_read_as_an_env_built_with_them(serving):
    sock = _raw_client(serving.port)
    angles = " ".join(f"{a:g}" for a in SIMPLE_DRIVER_BEAMS_DEG)
    sock.send(f"SCR(init {angles})".encode())
    assert sock.recv(65536) == IDENTIFIED
    served = _state(sock.recv(65536))
    env = LaneKeepingEnv("racetrack", beams_deg=SIMPLE_DRIVER_BEAMS_DEG)
    _obs, info = env.reset(seed=0)  # the server's first episode: seed 0
    env.close()
    np.testing.assert_allclose(served.track, info["scr"].track, rtol=1e-5)
    assert not np.allclose(served.track, _a_state().track)  # not the default angles


@pytest.mark.slow
def test_a_client_that_sends_garbage_before_identifying_is_still_served(serving, caplog):
    sock = _raw_client(serving.port)
    garbage = [b"\xff\xfe\x00", b"x" * 65_000, b"(steer 0)", b"SCR(init 1 2 3)", b"hello"]
    with caplog.at_level(logging.WARNING, logger="lkbench.scr.server"):
        for datagram in garbage:
            sock.send(datagram)
        state = _identify(sock)
    assert state.distRaced == 0.0
    assert len(caplog.records) == len(garbage)  # one line each
    assert all("\n" not in r.getMessage() for r in caplog.records)


@pytest.mark.slow
def test_bad_messages_in_a_race_get_the_state_again_and_the_race_goes_on(serving, caplog):
    sock = _raw_client(serving.port)
    first = _identify(sock)
    bad = [b"(steer", b"(steer nan)", b"(wings 1)", b"\x80\x81", b"y" * 65_000, b"(accel 1 2)"]
    with caplog.at_level(logging.WARNING, logger="lkbench.scr.server"):
        for datagram in bad:
            sock.send(datagram)
            again = _state(sock.recv(65536))
            assert again == first  # the same step: nothing moved
        sock.send(b"(accel 7)(steer 0)")  # out of range: clipped, and a step
        moved = _state(sock.recv(65536))
    assert len(caplog.records) == len(bad) + 1
    assert "clipped accel" in caplog.records[-1].getMessage()
    assert moved.speedX > first.speedX


@pytest.mark.slow
def test_a_second_address_is_refused_while_a_client_races(serving, caplog):
    sock = _raw_client(serving.port)
    _identify(sock)
    intruder = _raw_client(serving.port)
    intruder.settimeout(0.5)
    with caplog.at_level(logging.WARNING, logger="lkbench.scr.server"):
        intruder.send(b"SCR(init)")
        intruder.send(format_action(0.0, 1.0, 0.0))
        with pytest.raises(TimeoutError):
            intruder.recv(65536)
    assert sum("refused" in r.getMessage() for r in caplog.records) == 2
    sock.send(format_action(0.0, 1.0, 0.0))  # the racing client is still served
    assert _state(sock.recv(65536)).speedX > 0


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"timeout_s": 0.5}], indirect=True)
def test_a_vanished_client_ends_its_episode_and_the_next_client_is_served(serving):
    gone = _raw_client(serving.port)
    _identify(gone)
    gone.close()  # vanishes mid-race
    sock = _raw_client(serving.port)
    state = _identify(sock)  # accepted once the timeout has ended the episode
    assert state.distRaced == 0.0
    assert serving.server.ends[0].cause == "timeout"


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"realtime": True}], indirect=True)
def test_realtime_repeats_a_late_client_s_last_action(serving):
    sock = _raw_client(serving.port)
    first = _identify(sock)
    sock.send(format_action(0.0, 1.0, 0.0))
    speeds = [_state(sock.recv(65536)).speedX for _ in range(5)]  # no answers from here
    assert speeds[-1] > max(first.speedX, speeds[0])  # full throttle, again and again


_WRONG_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet="0123456789.-+eE", max_size=8),
    st.text(max_size=8).filter(lambda t: "(" not in t and ")" not in t),
)
_WRONG_MESSAGES = st.lists(
    st.tuples(
        st.sampled_from(["steer", "accel", "brake", "gear", "clutch", "focus", "wings", "x"]),
        st.lists(_WRONG_VALUES, max_size=3),
    ),
    max_size=8,
).map(lambda fields: "".join(f"({n} {' '.join(vs)})" for n, vs in fields).encode("utf-8"))


@pytest.mark.slow
@settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(datagram=st.one_of(st.binary(max_size=3000), _WRONG_MESSAGES))
def test_random_datagrams_never_break_the_server(serving, datagram):
    sock = getattr(serving, "sock", None)
    if sock is None:
        serving.sock = sock = _raw_client(serving.port)
        _identify(sock)
    sock.send(datagram)
    reply = sock.recv(65536)  # every datagram is answered: a state, or a new race
    if reply == IDENTIFIED:  # random bytes that happen to identify
        reply = sock.recv(65536)
    if reply in (RESTART, SHUTDOWN):
        _identify(sock)
    else:
        _state(reply)
    assert serving.thread.is_alive()


# --- lkbench scr-server, the command ---------------------------------------------------


@pytest.fixture
def start_server() -> Iterator[Callable[..., tuple[subprocess.Popen, int]]]:
    """Start ``lkbench scr-server ARGS --port 0``; (process, port). A server the test
    left running (it failed half-way) is killed afterwards, not left waiting."""
    started: list[subprocess.Popen] = []

    def start(*args: str) -> tuple[subprocess.Popen, int]:
        server = subprocess.Popen(
            [sys.executable, "-m", "lkbench", "scr-server", *args, "--port", "0"],
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=interruptible,
        )
        started.append(server)
        line = server.stderr.readline()
        match = re.search(r"udp://127\.0\.0\.1:(\d+)", line)
        assert match, line
        return server, int(match.group(1))

    yield start
    for server in started:
        if server.poll() is None:
            server.kill()
            server.wait()


@pytest.mark.slow
def test_the_scr_example_driver_laps_restarts_and_is_shut_down_over_udp(start_server):
    length = LaneKeepingEnv("racetrack").track.length
    server, port = start_server("racetrack", "--episodes", "2", "--max-steps", "450")
    driver = SimpleDriver()  # identifies with its own beam angles, as in the manual's kit
    with SCRClient(port=port, beams_deg=SIMPLE_DRIVER_BEAMS_DEG) as client:
        episodes = drive(client, lambda state: driver.act(None, state), restart_after=400)
    _out, err = server.communicate(timeout=30)
    assert server.returncode == 0, err
    first, second = episodes
    assert first.steps == 400 and first.end == "restart"  # meta 1 after 400 steps
    assert first.distance_raced > length  # a lap and more...
    assert first.max_abs_track_pos < 1.0  # ...without leaving the road
    # --max-steps, last episode: the client saw the countdown's 5 states, the 450th
    # step's state too, and its answer got ***shutdown***
    assert second.steps == 5 + 451 and second.end == "shutdown"
    assert "episode 0 ended: meta after 395 steps" in err  # 400 states, 5 of the countdown
    assert "episode 1 ended: time-limit after 450 steps" in err


@pytest.mark.slow
def test_a_sumo_scenario_is_served_too(start_server):
    server, port = start_server("sumo-oval", "--episodes", "1", "--max-steps", "50")
    driver = SimpleDriver()
    with SCRClient(port=port, beams_deg=SIMPLE_DRIVER_BEAMS_DEG) as client:
        (episode,) = drive(client, lambda state: driver.act(None, state))
    server.communicate(timeout=30)
    assert server.returncode == 0
    assert episode.steps == 5 + 51 and episode.distance_raced > 0 and episode.end == "shutdown"


@pytest.mark.slow
def test_ctrl_c_shuts_the_racing_client_down_and_exits_130(start_server):
    server, port = start_server("racetrack")
    sock = _raw_client(port)
    _identify(sock)
    server.send_signal(signal.SIGINT)
    assert sock.recv(65536) == SHUTDOWN
    server.communicate(timeout=30)
    assert server.returncode == 130


def test_bad_arguments_are_one_line_and_exit_2():
    result = invoke("scr-server", "no-such-track", "--port", "0")
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    taken = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    taken.bind(("127.0.0.1", 0))
    result = invoke("scr-server", "racetrack", "--port", str(taken.getsockname()[1]))
    taken.close()
    assert result.returncode == 2
    assert "cannot listen on udp://127.0.0.1:" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_a_torcs_era_client_with_its_own_parser_drives_unchanged(start_server):
    """docs/torcs_era_client.py shares no code with lkbench (snakeoil's parsing and
    action string, five focus angles): a wire format bug that lkbench's own client and
    server share cannot hide from it."""
    length = LaneKeepingEnv("racetrack").track.length
    server, port = start_server("racetrack", "--episodes", "2", "--max-steps", "450")
    script = Path(__file__).resolve().parents[2] / "docs" / "torcs_era_client.py"
    client = subprocess.run(
        [sys.executable, str(script), "--port", str(port), "--restart-after", "400"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    server.communicate(timeout=30)
    assert client.returncode == 0 and server.returncode == 0, client.stderr
    episodes = re.findall(
        r"episode (\d): (\d+) steps, (\d+) m, max \|trackPos\| ([\d.]+)", client.stdout
    )
    # the second episode's countdown (5 states), its 450 steps and the state of its
    # last: 456 answered
    assert [(e[0], e[1]) for e in episodes] == [("0", "400"), ("1", "456")], client.stdout
    assert float(episodes[0][2]) > length and float(episodes[0][3]) < 1.0


# --- episode ends as TORCS clients see them ------------------------------------------


def _race_until_restart(sock: socket.socket, action: bytes, limit: int = 2000) -> list[SCRState]:
    """What a snakeoil-style client sees: every state, answered with ``action``,
    until a control string comes instead of a state (snakeoil stops there and keeps
    its last state, so an end it never got the state of is an end it never sees)."""
    states = [_identify(sock)]
    for _ in range(limit):
        sock.send(action)
        reply = sock.recv(65536)
        if reply in (RESTART, SHUTDOWN):
            return states
        states.append(_state(reply))
    raise AssertionError("no restart")


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"max_steps": 100, "countdown_s": 1.0}], indirect=True)
def test_the_client_sees_the_state_of_the_step_limit_then_the_restart(serving):
    states = _race_until_restart(_raw_client(serving.port), b"(accel 0.5)(steer 0)")
    assert len(states) == 5 + 101  # the countdown's, the reset's and the 100 steps'
    # every state a new one (none frozen): the clock advances 0.2 s a step
    assert all(b.curLapTime > a.curLapTime for a, b in itertools.pairwise(states))
    assert serving.server.ends[0].cause == "time-limit" and serving.server.ends[0].steps == 100


@pytest.mark.slow
@pytest.mark.parametrize("serving", [{"termination": "out-of-track"}], indirect=True)
def test_the_client_sees_the_car_off_the_track_before_the_restart(serving):
    """gym_torcs's own out-of-track check needs the state that left the road."""
    states = _race_until_restart(_raw_client(serving.port), b"(accel 1)(steer 1)")
    assert abs(states[-1].trackPos) > 1.0  # the state that ended the episode
    assert all(abs(s.trackPos) <= 1.0 for s in states[:-1])
    assert serving.server.ends[0].cause == "out-of-track"


@pytest.mark.slow
@pytest.mark.parametrize(
    "serving", [{"termination": "out-of-track", "episode_ends": "client"}], indirect=True
)
def test_in_client_mode_only_the_client_ends_the_episode(serving):
    """As TORCS: the car drives on off the road until the client's own check sends
    meta 1."""
    sock = _raw_client(serving.port)
    _identify(sock)
    off_road = 0
    for _ in range(300):
        sock.send(b"(accel 1)(steer 1)")
        state = _state(sock.recv(65536))
        off_road += abs(state.trackPos) > 1.0
    assert off_road > 20  # many states past the edge, no restart
    sock.send(b"(meta 1)")
    assert sock.recv(65536) == RESTART
    deadline = time.monotonic() + 5
    while not serving.server.ends and time.monotonic() < deadline:
        time.sleep(0.01)
    assert serving.server.ends[0].cause == "meta"


def test_episode_ends_is_checked():
    with pytest.raises(InputError, match="episode ends"):
        ServerConfig("racetrack", episode_ends="nobody")


def test_the_server_identifies_a_client_before_its_warm_up_has_finished(monkeypatch):
    """The server binds and answers identifications while its warm-up (building the
    env, SUMO's start, the first reset) still runs: held here until released, it does
    not keep ***identified*** from a client, only the first state."""
    release = threading.Event()
    warm_up = SCRServer._warm_up

    def held(self):
        release.wait(timeout=30)
        warm_up(self)

    monkeypatch.setattr(SCRServer, "_warm_up", held)
    running = Running(scenario="racetrack", countdown_s=0.0)
    try:
        sock = _raw_client(running.port)
        sock.send(b"SCR(init)")
        assert sock.recv(65536) == IDENTIFIED  # the warm-up has not even begun
        sock.settimeout(0.3)
        with pytest.raises(TimeoutError):  # no state before the env exists
            sock.recv(65536)
        release.set()
        sock.settimeout(30)
        assert sock.recv(65536).startswith(b"(angle")
    finally:
        release.set()
        running.stop()


# --- several cars on one track (--cars) ------------------------------------------------


def _race_simple_drivers(ports: list[int]) -> list[list]:
    """A SimpleDriver client on each port, each in its own thread, until shutdown."""
    logs: list[list] = [[] for _ in ports]

    def race(k: int) -> None:
        driver = SimpleDriver()
        with SCRClient(port=ports[k], beams_deg=SIMPLE_DRIVER_BEAMS_DEG) as client:
            logs[k] = drive(client, lambda state: driver.act(None, state), keep_states=True)

    threads = [threading.Thread(target=race, args=(k,), daemon=True) for k in range(len(ports))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    return logs


@pytest.mark.slow
def test_three_simple_drivers_race_on_one_track():
    """--cars 3: three clients on three ports, one race. Each client's states are the
    race env's (the others in its opponent sectors; RaceEnv's tests check the bearings
    against the cars' positions); racePos ranks the race distance (distRaced less the
    grid place's distance behind car 0) at every step; contacts are damage, counted
    once per contact of a pair; lockstep: every car saw every step."""
    from lkbench.backends.base import GRID_GAP_M
    from lkbench.task.race import RaceEnv

    running = Running(scenario="racetrack", cars=3, countdown_s=0.0, max_steps=300, episodes=1)
    try:
        ports = [address[1] for address in running.server.addresses]
        assert len(set(ports)) == 3
        logs = _race_simple_drivers(ports)
    finally:
        running.stop()
    assert [len(log) for log in logs] == [1, 1, 1]
    episodes = [log[0] for log in logs]
    assert all(e.end == "shutdown" and len(e.states) == 301 for e in episodes)
    env = RaceEnv("racetrack", cars=3, beams_deg=SIMPLE_DRIVER_BEAMS_DEG)
    _, infos = env.reset(seed=0)  # the server's first race
    for k, episode in enumerate(episodes):
        first = episode.states[0]
        np.testing.assert_allclose(first.opponents, infos[f"car_{k}"]["scr"].opponents, atol=1e-3)
        assert (first.opponents < 200.0).sum() >= 2  # the two other cars (and traffic)
    for step in range(301):
        states = [e.states[step] for e in episodes]
        race = [s.distRaced - k * GRID_GAP_M for k, s in enumerate(states)]
        order = sorted(range(3), key=lambda k: (-race[k], k))
        assert [states[k].racePos for k in order] == [1, 2, 3]
    damage = [e.states[-1].damage for e in episodes]
    assert all(d == int(d) >= 0 for d in damage)
    assert max(e.distance_raced for e in episodes) > 300.0  # they raced


def test_cars_out_of_range_and_a_sumo_race_are_refused():
    with pytest.raises(InputError, match="cars: 1 to 10"):
        ServerConfig("racetrack", cars=0)
    with pytest.raises(InputError, match="past 65535"):
        ServerConfig("racetrack", port=65530, cars=8)
    with pytest.raises(InputError, match="highway-env scenarios only"):
        SCRServer(ServerConfig("sumo-oval", port=0, cars=2))


# --- gym_torcs, emulated ---------------------------------------------------------------
# gym_torcs's TorcsEnv and its snakeoil client, emulated from their published code
# (ugo-nama-kun/gym_torcs: gym_torcs.py, snakeoil3_gym.py). What the emulation keeps is
# what decides whether a training loop sees an episode's end: snakeoil's
# get_servers_input parses a state, or on ***restart*** / ***shutdown*** closes its
# socket and returns with its last state unchanged (then sends and reads nothing
# more); TorcsEnv.step sends the action, reads the answer and ends the episode (done,
# then meta 1) when the car is out of the track (track.min() < 0: SCR's -1
# rangefinders), runs backwards (cos(angle) < 0) or, after 500 steps, makes less than
# 5 km/h of progress; reset opens a new client (a new socket) that identifies again.


class SnakeoilClient:
    """snakeoil3_gym.Client, as far as the episode's end goes."""

    def __init__(self, port: int) -> None:
        self.so: socket.socket | None = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.so.settimeout(1.0)
        self.port = port
        self.S: dict[str, tuple[float, ...]] = {}
        self.R = {"accel": 0.2, "brake": 0.0, "steer": 0.0, "meta": 0}
        for _ in range(10):  # setup_connection: identify until answered
            self.so.sendto(b"SCR(init)", ("127.0.0.1", port))
            try:
                if self.so.recv(65536) == IDENTIFIED:
                    return
            except TimeoutError:
                continue
        raise AssertionError("not identified")

    def get_servers_input(self) -> None:
        if self.so is None:
            return
        while True:
            data = self.so.recv(65536)
            if data == IDENTIFIED:
                continue
            if data in (RESTART, SHUTDOWN):
                self.so.close()  # shutdown(): S keeps the last state
                self.so = None
                return
            self.S = parse_fields(decode(data))
            return

    def respond_to_server(self) -> None:
        if self.so is None:
            return
        r = self.R
        message = f"(accel {r['accel']})(brake {r['brake']})(steer {r['steer']})(meta {r['meta']})"
        self.so.sendto(message.encode(), ("127.0.0.1", self.port))


@dataclass
class TorcsEnv:
    """gym_torcs.TorcsEnv's step and reset (its launching of TORCS left out)."""

    port: int
    terminal_judge_start: int = 500
    termination_limit_progress: float = 5.0
    client: SnakeoilClient | None = None
    time_step: int = 0
    seen: list[dict] = field(default_factory=list)

    def reset(self) -> dict:
        if self.client is not None:  # not the first reset: meta 1 ends the episode
            self.client.R["meta"] = 1
            self.client.respond_to_server()
        self.time_step = 0
        self.client = SnakeoilClient(self.port)
        self.client.get_servers_input()
        self.seen = [self.client.S]
        return self.client.S

    def step(self, steer: float) -> tuple[dict, bool]:
        client = self.client
        assert client is not None
        client.R["steer"] = steer
        client.respond_to_server()
        client.get_servers_input()
        obs = client.S
        self.seen.append(obs)
        progress = obs["speedX"][0] * math.cos(obs["angle"][0])
        done = False
        if min(obs["track"]) < 0:
            done = True
        slow = progress < self.termination_limit_progress
        if self.terminal_judge_start < self.time_step and slow:
            done = True
        if math.cos(obs["angle"][0]) < 0:
            done = True
        if done:
            client.R["meta"] = 1
            client.respond_to_server()
        self.time_step += 1
        return obs, done


def _keep_lane(env: TorcsEnv) -> float:
    """snakeoil's example driver's steering: the angle to the road, less the offset."""
    state = env.client.S if env.client is not None else {}
    return state["angle"][0] * 10 / math.pi - state["trackPos"][0] * 0.10


def _fresh(state: dict) -> bool:
    """A state at the start of an episode (the race's clock and distance at zero)."""
    return state["distRaced"][0] == 0.0 and state["curLapTime"][0] <= 0.0


@pytest.mark.slow
def test_gym_torcs_sees_the_server_ending_an_episode_out_of_the_track():
    """--termination out-of-track: the state that left the road comes, gym_torcs's own
    check ends the episode on it (the step the server ended it), and its reset starts a
    fresh episode."""
    running = Running(scenario="racetrack", termination="out-of-track", countdown_s=0.0)
    try:
        env = TorcsEnv(running.port)
        env.reset()
        steps, done = 0, False
        while not done and steps < 300:
            obs, done = env.step(1.0)  # full left: off the road within seconds
            steps += 1
        assert done and min(obs["track"]) < 0
        assert _fresh(env.reset())  # identified again: the server had ended episode 0
        end = running.server.ends[0]
        assert end.cause == "out-of-track" and end.steps == steps  # gym_torcs's step
    finally:
        running.stop()


@pytest.mark.slow
def test_gym_torcs_sees_a_backwards_car_the_server_ended():
    """Scheme none ends an episode when the car turns horizontal on the road: the
    state is sent, and gym_torcs's backwards check (cos(angle) < 0) fires on it or
    on the step before."""
    running = Running(scenario="racetrack", termination="none", countdown_s=0.0)
    try:
        env = TorcsEnv(running.port)
        env.reset()
        done, steps = False, 0
        while not done and steps < 400:  # swerve hard left, then hard right: a spin
            obs, done = env.step(1.0 if steps % 12 < 6 else -1.0)
            steps += 1
        assert done
        assert abs(obs["angle"][0]) >= math.pi / 2 or min(obs["track"]) < 0
        assert _fresh(env.reset())
    finally:
        running.stop()


@pytest.mark.slow
def test_with_client_ends_gym_torcs_s_own_limit_restarts_without_a_frozen_state():
    """--episode-ends client (TORCS's behaviour toward SCR clients): the server never
    ends an episode, so nothing is frozen; DDPG-Keras-Torcs's loop ends each after
    its own step limit with reset() (meta 1), and the next starts fresh."""
    running = Running(scenario="racetrack", episode_ends="client", countdown_s=0.0)
    try:
        env = TorcsEnv(running.port)
        env.reset()
        for _ in range(2):
            for _ in range(100):
                _, done = env.step(_keep_lane(env))
                assert not done
            times = [s["curLapTime"][0] for s in env.seen]
            assert all(b > a for a, b in itertools.pairwise(times))  # none frozen
            assert _fresh(env.reset())
    finally:
        running.stop()


@pytest.mark.slow
def test_a_server_step_limit_is_an_end_pristine_snakeoil_cannot_see():
    """Why client mode exists: --max-steps in server mode sends the 100th state (no
    check of gym_torcs fires on it), then ***restart*** to the next action, on which
    snakeoil closes its socket and keeps its last state: gym_torcs steps on a frozen
    state with done false. TORCS itself never ends a race on a step count."""
    running = Running(scenario="racetrack", max_steps=100, countdown_s=0.0)
    try:
        env = TorcsEnv(running.port)
        env.reset()
        for _ in range(110):
            _, done = env.step(_keep_lane(env))
        assert not done and env.client is not None and env.client.so is None
        assert env.seen[-1] is env.seen[-5]  # the same state, again and again
        assert [e.cause for e in running.server.ends] == ["time-limit"]
    finally:
        running.stop()
