"""``lkbench scr-server``: serve a scenario to TORCS-era SCR clients."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from lkbench.cli.common import NoisyOption, ScenarioArg, TerminationOption, user_errors


def scr_server(
    scenario: ScenarioArg,
    port: Annotated[
        int,
        typer.Option(min=0, max=65535, help="UDP port of car 0 (SCR's first car: 3001; 0: any)."),
    ] = 3001,
    cars: Annotated[
        int,
        typer.Option(
            min=1,
            max=10,
            help="Cars in one race, one client each on consecutive ports from --port "
            "(TORCS: 3001-3010); each sees the others in its opponents and racePos. "
            "highway-env scenarios.",
        ),
    ] = 1,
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

    --cars N races N cars on one track, as TORCS's SCR races do: the race starts when
    every car's client has identified, steps (lockstep) when every car has acted, and
    restarts for all when any car's episode ends or any client sends meta 1; a client
    silent for --timeout leaves the race. docs/scr-server.md documents the protocol
    subset, the fixed fields and how TORCS's 20 ms ticks map to lkbench's steps. Ctrl-C
    sends ***shutdown*** to racing clients and exits 130. In lockstep the server and
    its client never run at once: on one core (taskset -c 0 for both) they go fastest.
    """
    import logging

    from lkbench.scr.server import SCRServer, ServerConfig

    logging.basicConfig(format="scr-server: %(message)s", level=logging.INFO, stream=sys.stderr)
    with user_errors():
        config = ServerConfig(
            scenario=scenario,
            host=host,
            port=port,
            cars=cars,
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
    where = server.where
    mode = ("realtime" if realtime else "lockstep") + (f", {cars} cars" if cars > 1 else "")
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
