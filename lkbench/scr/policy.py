"""A TORCS-era SCR client process as a policy: ``lkbench eval --policy "scr:COMMAND"``.

lkbench starts the client (``{port}`` in the command is replaced by the UDP port it
listens on), answers its identification as the SCR server does, and from then on
each of the evaluation's states is sent to the client and its answer is the action:
the evaluation protocol drives the env, the client drives the car, exactly as
``lkbench scr-server`` in lockstep. Between evaluation episodes the client gets
``***restart***`` and identifies again; after the last, ``***shutdown***``.

The client is evaluated as every cell is (scheme none, the fixed seeds, the
scenario's cap), so it must drive the whole episode: a client that sends ``meta 1``
(its own termination, gym_torcs's checks) in an evaluation episode is refused with a
message, not cut short. Its own beam angles (``SCR(init ...)``) are honoured: the env
is built with them (:attr:`SCRClientPolicy.beams_deg`).
"""

from __future__ import annotations

import hashlib
import shlex
import socket
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.core.errors import InputError
from lkbench.scr.protocol import (
    IDENTIFIED,
    RESTART,
    SHUTDOWN,
    ProtocolError,
    decode,
    format_state,
    parse_action,
    parse_init,
)
from lkbench.task.sensors import SCRState

#: The spec's prefix.
PREFIX = "scr:"
#: Seconds to wait for the client's identification, and for each of its answers.
IDENTIFY_TIMEOUT_S = 30.0
ANSWER_TIMEOUT_S = 10.0
#: How often a silent client's process is checked: one that has exited is given up.
POLL_S = 0.2


class SCRClientPolicy:
    """An SCR client process behind the evaluation's ``act``; :meth:`close` ends it."""

    kind = "scr-client"

    def __init__(self, command: str) -> None:
        self.spec = f"{PREFIX}{command}"
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.bind(("127.0.0.1", 0))
        port = self._socket.getsockname()[1]
        argv = shlex.split(command.replace("{port}", str(port)))
        if not argv:
            raise InputError("--policy scr: needs the client's command")
        self.sha256 = _first_file_sha256(argv)
        try:
            self._process = subprocess.Popen(
                argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
            )
        except OSError as err:
            self._socket.close()
            raise InputError(f"--policy {self.spec}: cannot start the client ({err})") from None
        self._client: tuple[str, int] | None = None
        self._episodes = 0
        self.beams_deg = self._await_identification()

    def act(self, observation: np.ndarray, state: SCRState | None = None) -> np.ndarray:
        assert state is not None  # the evaluation hands every state over
        if state.curLapTime == 0.0 and self._episodes > 0:  # a new evaluation episode
            self._send(RESTART)
            self._await_identification()
        if state.curLapTime == 0.0:
            self._episodes += 1
        self._send(format_state(state))
        while True:
            text = self._receive(ANSWER_TIMEOUT_S, "action")
            try:
                if parse_init(text) is not None:  # a late repeat of its identification
                    self._send(IDENTIFIED)
                    continue
                action = parse_action(text)
            except ProtocolError as err:
                raise InputError(f"--policy {self.spec}: the client sent {err}") from None
            if action.meta:
                raise InputError(
                    f"--policy {self.spec}: the client ended an evaluation episode itself "
                    "(meta 1); an evaluation drives the whole episode: turn its own "
                    "termination off"
                )
            return np.array([action.steer, action.accel, action.brake], dtype=np.float32)

    def identity(self) -> dict[str, Any]:
        return {"policy": self.spec, "policy_kind": self.kind, "policy_sha256": self.sha256}

    def close(self) -> None:
        """Tell the client the race is over, and see that its process ends."""
        try:
            self._send(SHUTDOWN)
            self._process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        finally:
            self._socket.close()

    def _await_identification(self) -> tuple[float, ...]:
        deadline = time.monotonic() + IDENTIFY_TIMEOUT_S
        while True:
            text = self._receive(deadline - time.monotonic(), "identification")
            try:
                found = parse_init(text)
            except ProtocolError as err:
                raise InputError(f"--policy {self.spec}: {err}") from None
            if found is not None:
                self._send(IDENTIFIED)
                return found.beams

    def _receive(self, timeout_s: float, what: str) -> str:
        """The next datagram of the client, waiting at most ``timeout_s``; a client
        whose process has ended is given up at once (what it sent before is read)."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            self._socket.settimeout(max(min(left, POLL_S), 1e-3))
            try:
                datagram, sender = self._socket.recvfrom(65536)
            except TimeoutError:
                if left <= POLL_S or self._process.poll() is not None:
                    raise InputError(self._silence(what)) from None
                continue
            if self._client is None:
                self._client = sender
            if sender == self._client:
                try:
                    return decode(datagram)
                except ProtocolError as err:
                    raise InputError(f"--policy {self.spec}: {err}") from None

    def _silence(self, what: str) -> str:
        code = self._process.poll()
        said = self._process.stderr.read() if code is not None and self._process.stderr else ""
        last = said.strip().splitlines()[-1] if said.strip() else ""
        status = f"exited with code {code}" if code is not None else "is running"
        return (
            f"--policy {self.spec}: no {what} from the client (it {status}"
            + (f": {last}" if last else "")
            + ")"
        )

    def _send(self, message: bytes) -> None:
        if self._client is not None:
            self._socket.sendto(message, self._client)


def _first_file_sha256(argv: list[str]) -> str | None:
    """The hash of the command's script (its first argument that is a file other than
    the interpreter), which is what the record says was evaluated."""
    for arg in argv[1:] if len(argv) > 1 else argv:
        path = Path(arg)
        if path.suffix and path.is_file():
            return hashlib.sha256(path.read_bytes()).hexdigest()
    return None
