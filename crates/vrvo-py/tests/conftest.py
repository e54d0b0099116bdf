"""Shared paths and helpers of the vrvo package's tests."""

import os
import pathlib

import pytest

#: The repository root (the tests run from a source checkout).
ROOT = pathlib.Path(__file__).resolve().parents[3]
#: RVO2's reference trajectories (crates/vrvo-vo/tests/data/rvo2/README.md).
RVO2_DATA = ROOT / "crates" / "vrvo-vo" / "tests" / "data" / "rvo2"
#: The shipped scenarios.
SCENARIOS = ROOT / "scenarios"
#: RVO2's conformance tolerance of the Rust tests (vrvo_vo::CONFORMANCE_TOLERANCE), m.
CONFORMANCE_TOLERANCE = 1e-5


def import_pyrvo():
    """pyrvo (RVO2 wrapped with pybind11), or a skip when it is not installed.

    `.ci/run` installs it and sets VRVO_REQUIRE_PYRVO=1, and then its absence fails the test.
    """
    if os.environ.get("VRVO_REQUIRE_PYRVO") == "1":
        import pyrvo  # noqa: F401  (fails loudly when missing)

        return pyrvo
    return pytest.importorskip("pyrvo")
