"""The scenario files bundled with lkbench (installed as ``lkbench.scenarios``)."""
