"""Tests train in-process as the worker does: one torch and one numba thread (lkbench.agents)."""

from lkbench.agents import one_thread_per_process

one_thread_per_process()
