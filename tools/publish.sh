#!/bin/sh
# Regenerate leaderboards/ from exactly the committed (or staged) records, with the
# committed code: a checkout of the index, so pending cells and uncommitted code of
# the working tree cannot leak into published files. Usage: tools/publish.sh
set -e
root=$(git rev-parse --show-toplevel)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$root"
git checkout-index -a --prefix="$tmp/"
rm -rf "$tmp/leaderboards"  # the committed files, some perhaps of suites that are gone
(cd "$tmp" && PYTHONSAFEPATH=1 PYTHONPATH="$tmp" python -m lkbench leaderboard --results results --out leaderboards)
rm -f leaderboards/*
cp "$tmp"/leaderboards/* leaderboards/
git status --short leaderboards | head -20
