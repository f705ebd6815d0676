"""What the tests share: the repository and the `accelcal` command they compare with."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def accelcal_bin():
    """The command built by `cargo test` / `cargo build` (CI sets ACCELCAL_BIN)."""
    env = os.environ.get("ACCELCAL_BIN")
    candidates = [Path(env)] if env else [
        REPO / "target" / "release" / "accelcal",
        REPO / "target" / "debug" / "accelcal",
    ]
    for c in candidates:
        if c.is_file():
            return str(c)
    pytest.skip("the accelcal command is not built (cargo build) and ACCELCAL_BIN is unset")
