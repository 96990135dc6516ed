"""``python -m lkbench``: the same CLI as the ``lkbench`` command."""

from lkbench.cli import main

main()
