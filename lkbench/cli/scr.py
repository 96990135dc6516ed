"""``lkbench scr-server``: serve a scenario to TORCS-era SCR clients."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from lkbench.cli.common import NoisyOption, ScenarioArg, TerminationOption, user_errors


def scr_server(
    scenario: ScenarioArg,
    port: Annotated[
        int, typer.Option(min=0, max=65535, help="UDP port (SCR's first car: 3001; 0: any).")
    ] = 3001,
    host: Annotated[
        str, typer.Option(help="Address to bind (0.0.0.0 serves other machines too).")
    ] = "127.0.0.1",
    termination: TerminationOption = "none",
    max_steps: Annotated[
        int | None, typer.Option(min=1, help="Steps per episode (default: the scenario's).")
    ] = None,
    episodes: Annotated[
        int, typer.Option(min=0, help="Episodes before ***shutdown*** (0: until Ctrl-C).")
    ] = 0,
    noisy: NoisyOption = False,
    realtime: Annotated[
        bool,
        typer.Option(
            help="SCR's timing: a step every policy period of wall time, a late client's "
            "last action repeated (default: lockstep, a step per action)."
        ),
    ] = False,
    timeout: Annotated[
        float, typer.Option(min=0.01, help="Seconds of client silence that end an episode.")
    ] = 10.0,
    seed: Annotated[int, typer.Option(help="Episode k is reset with seed + k.")] = 0,
    episode_ends: Annotated[
        str,
        typer.Option(
            help="server: the termination scheme and the step limit end episodes (the "
            "last state is sent, ***restart*** answers the next message); client: only "
            "the client's meta 1 and an explicit --max-steps do, as in TORCS."
        ),
    ] = "server",
    countdown: Annotated[
        float,
        typer.Option(
            min=0.0,
            max=10.0,
            help="Seconds of TORCS's start countdown before the race: states with a "
            "negative curLapTime from -0.98 s on, the car held on the grid (0: none).",
        ),
    ] = 1.0,
    client_id: Annotated[
        str | None,
        typer.Option(
            "--id",
            help="Serve only the client that identifies with this id (default: any id "
            "that starts with SCR, as TORCS: SCR, SCRbot, SCR-3001...).",
        ),
    ] = None,
) -> None:
    """Serve SCENARIO over the SCR championship's UDP protocol, so that TORCS-era
    clients (snakeoil, gym_torcs, the C++ and Java kits) drive it unchanged.

    One car per server; run servers on consecutive ports for several cars (independent
    races). docs/scr-server.md documents the protocol subset, the fixed fields and how
    TORCS's 20 ms ticks map to lkbench's steps. Ctrl-C sends ***shutdown*** to a racing
    client and exits 130. In lockstep the server and its client never run at once: on
    one core (taskset -c 0 for both) they go fastest.
    """
    import logging

    from lkbench.scr.server import SCRServer, ServerConfig

    logging.basicConfig(format="scr-server: %(message)s", level=logging.INFO, stream=sys.stderr)
    with user_errors():
        config = ServerConfig(
            scenario=scenario,
            host=host,
            port=port,
            termination=termination,
            max_steps=max_steps,
            episodes=episodes,
            noisy=noisy,
            realtime=realtime,
            timeout_s=timeout,
            seed=seed,
            client_id=client_id,
            episode_ends=episode_ends,
            countdown_s=countdown,
        )
        server = SCRServer(config)
    where = "{}:{}".format(*server.address)
    mode = "realtime" if realtime else "lockstep"
    print(
        f"scr-server: {scenario} on udp://{where} ({mode}); waiting for SCR(init ...)",
        file=sys.stderr,
        flush=True,
    )
    try:
        with user_errors():  # a simulator that failed to start, at the first client
            ends = server.serve()
    except KeyboardInterrupt:
        print("scr-server: interrupted", file=sys.stderr)
        raise typer.Exit(130) from None
    finally:
        server.close()
    print(f"scr-server: {len(ends)} episodes served", file=sys.stderr)


def register(app: typer.Typer) -> None:
    app.command("scr-server")(scr_server)
