"""Shared paths and helpers of the vrvo package's tests."""

import os
import pathlib
import sys
import threading
import time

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


def releases_the_gil(call, attempts=1000, limit_s=120.0):
    """Whether `call()` lets another Python thread run while it runs: whether it releases the GIL.

    Decided without a timing threshold. Forced GIL switches are turned off (a switch interval of
    1000 s), so this thread runs Python code only when the other thread releases the GIL. The other
    thread calls `call()` again and again, until this thread has recorded a time strictly between
    the start and the end of one call (True), for at most `attempts` calls or `limit_s` seconds
    (False). A loaded machine only makes it take more calls.
    """
    ticks = []
    seen = []

    def worker():
        deadline = time.perf_counter() + limit_s
        for _ in range(attempts):
            first = len(ticks)
            start = time.perf_counter()
            call()
            end = time.perf_counter()
            if any(start < t < end for t in ticks[first:]):
                seen.append(True)
                return
            if end > deadline:
                return

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        thread = threading.Thread(target=worker)
        thread.start()
        while thread.is_alive():
            ticks.append(time.perf_counter())
            # Releases the GIL, so that the worker can go on once its call has returned.
            time.sleep(0.001)
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    return bool(seen)
