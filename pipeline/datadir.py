"""Where the real human recordings are: ``IMITATE_DATA_DIR``, else ``../shared/data``."""

from __future__ import annotations

import os
from pathlib import Path

DATA_ENV = "IMITATE_DATA_DIR"
PROJECT_ROOT = Path(__file__).resolve().parent.parent


def data_dir() -> Path:
    """The folder of real recordings (see ``data/registry.toml`` for where they come from).

    ``$IMITATE_DATA_DIR`` when set, else ``../shared/data`` beside the project root. The folder
    may not exist; callers check.
    """
    env = os.environ.get(DATA_ENV)
    if env:
        return Path(env)
    return PROJECT_ROOT.parent / "shared" / "data"
