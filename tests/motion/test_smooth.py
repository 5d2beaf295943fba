"""Shortcut smoothing's edge test: checking an edge's states middle-first in growing batches
gives the answer of checking them all at once, with fewer states checked when one is invalid."""

import numpy as np
import pytest

from dualasm.motion._smooth import FIRST_BATCH, blocked, spread_order


@pytest.mark.parametrize("n", [0, 1, 2, 3, 7, 8, 9, 100, 257])
def test_the_spread_order_is_every_index_once_halving_the_range(n):
    order = spread_order(n)
    assert sorted(order.tolist()) == list(range(n))
    if n >= 8:  # the first four already spread over the range
        assert np.all(np.diff(np.sort(order[:4])) >= n // 8)


def test_blocked_answers_as_checking_every_state_and_stops_early():
    rng = np.random.default_rng(0)
    for _ in range(300):
        n = int(rng.integers(1, 120))
        invalid = rng.random(n) < rng.choice([0.0, 0.01, 0.1, 0.5])
        states = np.arange(n, dtype=float)[:, None]
        seen = []

        def check(s, invalid=invalid, seen=seen):
            seen.extend(s[:, 0].astype(int).tolist())
            return invalid[s[:, 0].astype(int)].astype(np.int8)

        assert blocked(check, states) == bool(invalid.any())
        assert len(seen) == len(set(seen))  # no state checked twice
        if not invalid.any():
            assert sorted(seen) == list(range(n))
    middle = np.zeros(101, dtype=bool)
    middle[45:56] = True  # an obstacle across the middle of the edge is found in the first batch
    checked = []
    assert blocked(lambda s: checked.append(len(s)) or middle[s[:, 0].astype(int)], np.arange(101.0)[:, None])
    assert checked == [FIRST_BATCH]
