"""Records are written whole, as strict JSON, readable by the group and others."""

from __future__ import annotations

import math
import os
import stat

import pytest

from lkbench.core.jsonio import read_json, write_json


def test_files_get_the_user_s_umask_not_the_temporary_file_s(tmp_path):
    old = os.umask(0o022)
    try:
        write_json(tmp_path / "a.json", {"x": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644


def test_non_finite_numbers_become_null_and_are_refused_on_reading(tmp_path):
    write_json(tmp_path / "a.json", {"x": math.nan, "y": [math.inf, 1.0]})
    assert read_json(tmp_path / "a.json") == {"x": None, "y": [None, 1.0]}
    (tmp_path / "b.json").write_text('{"x": NaN}')
    with pytest.raises(ValueError, match="NaN is not JSON"):
        read_json(tmp_path / "b.json")
