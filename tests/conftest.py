"""Shared fixtures for the pytest suite."""

from __future__ import annotations

import matplotlib
import pytest

matplotlib.use("Agg")

import exoctl  # noqa: E402


@pytest.fixture(scope="session")
def leg() -> exoctl.SeaLeg:
    return exoctl.SeaLeg()


@pytest.fixture(scope="session")
def gait() -> exoctl.GaitReference:
    return exoctl.GaitReference()
