"""Tests train in-process as the worker does: one torch thread (lkbench.agents)."""

from lkbench.agents import one_torch_thread

one_torch_thread()
