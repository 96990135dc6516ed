"""JSON Schemas of the files lkbench writes for other tools (docs/record-format.md)."""
