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
    """gaitdyn's synthetic walking trial (1.80 m, 72.6 kg, male; 3 cycles), generated once per test session."""
    from gaitdyn.datasets import generate_trial

    return generate_trial(1.80, 72.6, "male")


@pytest.fixture(scope="session")
def synthetic_files(synthetic_trial, tmp_path_factory):
    """:func:`synthetic_trial` written once per session: ``{"c3d", "truth", "urdf"}`` paths (read only)."""
    from gaitdyn.datasets import write_trial

    return write_trial(synthetic_trial, tmp_path_factory.mktemp("synthetic") / "trial")
