"""Hyperparameters as data: one YAML file per algorithm, keyed by scenario."""
