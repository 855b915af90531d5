"""Shared test fixtures: the real material in ../shared/data, skipped when absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("LIVESKETCH_SHARED_DATA", REPO.parent / "shared" / "data"))
EXAMPLES = REPO / "examples"


def shared_data_or_skip(*parts: str) -> Path:
    """Return ``../shared/data/<parts>``, or skip the test with a reason when it is absent."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"real test material not available: {path} is absent (kept outside the repo)")
    return path


@pytest.fixture
def shared_data() -> Path:
    return shared_data_or_skip()
