"""The contestants: tile-coded Q-learning (own), and Stable-Baselines3 agents.

Every agent, built-in or a user's, is reached through the contestant API
(:mod:`lkbench.agents.contestant`; the built-ins are :mod:`lkbench.agents.builtin`); torch and
Stable-Baselines3 are imported only when an SB3 agent is built. Importing lkbench
changes nothing of the process: where a training process starts (``lkbench train``,
a bench cell's worker, the benchmarks) it calls :func:`one_thread_per_process`.
"""

import os
import sys

#: The environment that gives a process (and the processes it starts) one thread of
#: OpenMP (torch), MKL and numba.
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}


def one_thread_per_process() -> None:
    """One compute thread for this process, torch's and numba's: on 2 cores, torch's
    default threads make two parallel trainings 6.5x slower, and numba's (the fast
    path's env step is a parallel loop) leave an OpenMP team that torch's fused Adam
    then joins: with the other core busy, each update waits a time slice for it
    (SAC on the fast path 2-13x slower: benchmarks/thread_trap.py). Call it before
    torch and numba are imported where possible (their environment variables only
    count then); a library already loaded gets its pool set."""
    numba = sys.modules.get("numba")
    environment = dict(ONE_THREAD)
    if numba is not None:  # its pool's size was read at import: a different value in
        # the environment makes numba's next compilation raise (it reloads its config)
        environment["NUMBA_NUM_THREADS"] = str(numba.config.NUMBA_NUM_THREADS)
        numba.set_num_threads(1)
    os.environ.update(environment)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)
