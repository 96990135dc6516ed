"""The floor every layer stands on: lkbench's error types, strict JSON records, name
lookups, resolving a bundled name or a file, safe XML parsing and the version.

Nothing here imports a simulator, gymnasium or another lkbench package.
"""
