"""One run: training a cell into its run directory (with checkpoints), the one
evaluation protocol, and the provenance every run records."""
