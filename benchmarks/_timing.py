"""Interleaved timing shared by the benchmarks: candidates and baselines alternate in one loop.

The machine is shared (other engineers run tests on its two cores), so
absolute times drift within a run.  Each round times every case once, in
turn, and the medians over the rounds are compared: a load change hits the
candidate and its baseline alike, and the ratio of medians is what the
benchmarks report against their targets.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["interleaved", "verdict"]


def interleaved(cases, rounds=7, number=1, setup=None):
    """Median time (s) per call of each case, the cases alternating in every round.

    Parameters
    ----------
    cases : dict of str -> callable
        The calls to time (no arguments).
    rounds : int
        Rounds; every case runs ``number`` times in each.
    number : int
        Calls per case and round (their mean is one sample).
    setup : callable, optional
        Called with the case name before each sample (not timed), e.g. to
        build a fresh object so that no cache is measured.

    Returns
    -------
    dict of str -> float
        Median seconds per call.
    """
    samples = {k: [] for k in cases}
    for _ in range(rounds):
        for name, fn in cases.items():
            arg = setup(name) if setup is not None else None
            t0 = time.perf_counter()
            for _ in range(number):
                fn() if arg is None else fn(arg)
            samples[name].append((time.perf_counter() - t0) / number)
    return {k: float(np.median(v)) for k, v in samples.items()}


def verdict(value, target, below=True):
    """``"PASS"`` when ``value`` is at most (``below``) or at least the target, else ``"FAIL"``."""
    ok = value <= target if below else value >= target
    return "PASS" if ok else "FAIL"
