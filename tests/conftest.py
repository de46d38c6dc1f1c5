"""Shared fixtures. Tests write only to tmp_path and set the environment they need."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

from pipeline.datadir import DATA_ENV
from pipeline.datadir import data_dir as _data_dir


@pytest.fixture(scope="session")
def data_dir():
    """The real recordings. Missing: a failure under CI=true, a skip elsewhere."""
    path = _data_dir()
    if not path.is_dir():
        msg = f"real recordings not found at {path} (set {DATA_ENV})"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(msg)
        pytest.skip(msg)
    return path
