"""The SCR championship's UDP protocol: its message format, a server that lets
TORCS-era clients drive lkbench, and a client for lkbench's own drivers."""
