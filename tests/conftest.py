"""Shared test fixtures: where the team's shared CAD data lives (`<repo>/../shared/data`)."""

from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
SKIP_REASON = "../shared/data not present"


def pytest_configure(config):
    config.addinivalue_line("markers", "requires_shared_data: skip unless ../shared/data exists")


def pytest_runtest_setup(item):
    if item.get_closest_marker("requires_shared_data") and not SHARED_DATA.is_dir():
        pytest.skip(SKIP_REASON)


@pytest.fixture
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.skip(SKIP_REASON)
    return SHARED_DATA
