"""The benchmark harness: suites -> cells -> executors (local processes or Ray) -> records.

``lkbench bench`` is its command; see :mod:`lkbench.bench.suites` for the suite
format, :mod:`lkbench.bench.cells` for a cell's identity and directory, and
:mod:`lkbench.bench.runner` for resuming, retries and the lock.
"""
