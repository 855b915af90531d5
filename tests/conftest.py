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


@pytest.fixture(scope="session", autouse=True)
def _widgets_application_before_any_render(qapp):
    """Create the QApplication before any test renders a frame.

    Qt allows one application object per process; if a batch export created the
    renderer's QGuiApplication first, a later widget test would abort the whole run.
    """
    return qapp
