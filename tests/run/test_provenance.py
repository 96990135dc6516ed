"""What a record says of the code that made it."""

from __future__ import annotations

from lkbench.run import provenance


def test_a_commit_is_dirty_exactly_when_lkbench_s_code_has_changes(monkeypatch):
    """Results written beside a run (a suite running in the background) are not code:
    only uncommitted changes to lkbench/ make a record's commit dirty, the rule the
    reported suites refuse and --allow-dirty marks by."""
    monkeypatch.setattr(provenance, "uncommitted_changes", lambda: [])
    clean = provenance.git_commit()
    assert clean is not None and not clean.endswith("-dirty") and len(clean) == 40
    monkeypatch.setattr(provenance, "uncommitted_changes", lambda: [" M lkbench/run/train.py"])
    assert provenance.git_commit() == f"{clean}-dirty"
