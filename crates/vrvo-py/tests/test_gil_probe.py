"""The tests' GIL probe (conftest.releases_the_gil) tells a call that releases the GIL from one that
holds it, whatever the machine's load."""

import time

from conftest import releases_the_gil


def test_the_probe_sees_a_call_that_releases_the_gil():
    assert releases_the_gil(lambda: time.sleep(0.005))


def test_the_probe_sees_a_call_that_holds_the_gil():
    def busy():
        # Pure Python for about 10 ms: it holds the GIL throughout.
        total = 0
        for k in range(200_000):
            total += k
        return total

    assert not releases_the_gil(busy, attempts=20)
