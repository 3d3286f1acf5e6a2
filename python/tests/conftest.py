"""What several test files share."""

import threading
import time

import pytest


def _assert_gil_released(work):
    """Runs ``work`` in a thread and checks that this thread kept running
    through the middle half of the call (it cannot while the GIL is held)."""
    window = {}

    def run():
        window["t0"] = time.perf_counter()
        work()
        window["t1"] = time.perf_counter()

    worker = threading.Thread(target=run)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    t0, t1 = window["t0"], window["t1"]
    assert t1 - t0 > 0.05, "the batch is long enough to tell"
    middle = [t for t in ticks if t0 + 0.25 * (t1 - t0) < t < t0 + 0.75 * (t1 - t0)]
    # With the GIL held, this thread could not run at all inside the call.
    assert len(middle) >= 5, (len(middle), t1 - t0)


@pytest.fixture
def gil_probe():
    """``gil_probe(work)``: asserts that the call ``work()`` releases the GIL."""
    return _assert_gil_released
