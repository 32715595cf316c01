"""Shared test fixtures.

Tests that read the real recordings in ``../shared/data`` use :func:`shared_file`: on CI
(``CI=true``) a missing file is a failure, elsewhere the test is skipped with the reason.
"""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GAITDYN_SHARED", ROOT.parent / "shared"))
ON_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def shared_path(*parts: str) -> Path:
    """Path of a file under ``../shared``; fail on CI, skip elsewhere, when it is missing."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        msg = f"shared data file {path} is missing"
        if ON_CI:
            pytest.fail(msg + " (CI=true: real-data tests may not skip)")
        pytest.skip(msg)
    return path


@pytest.fixture
def shared_file():
    """Return :func:`shared_path`, for tests that take it as a fixture."""
    return shared_path


@pytest.fixture(scope="session")
def synthetic_trial():
    """One synthetic walking trial (:func:`gaitdyn.datasets.generate_trial` defaults: 3 cycles, 100 Hz)."""
    from gaitdyn.datasets import generate_trial

    return generate_trial()
