"""Shared fixtures: the repository root, for tests that read README.md or shipped files."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def root() -> Path:
    return ROOT
