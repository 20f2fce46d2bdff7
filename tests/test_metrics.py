"""Tracking metrics (tdcim_cosim.experiment.metrics): each figure bit for bit its plain
numpy definition, on columns of a recorder-like table, NaN and irregular times included."""

from __future__ import annotations

import numpy as np
import pytest

from tdcim_cosim.experiment.metrics import CHATTER_WINDOW, tracking_metrics


def _definition(time, q_d, q, tau):
    """The metrics as their definitions read (numpy's median, one call per figure)."""
    e = (q_d - q) * np.rad2deg(1.0)
    abs_e = np.where(np.isfinite(e), np.abs(e), np.inf)
    i = np.argmax(abs_e, axis=0)
    step = float(np.median(np.diff(time)))
    width = max(1, int(round(CHATTER_WINDOW / step))) if step > 0 else 1
    variation = np.sum(np.abs(np.diff(tau, axis=0)), axis=0)
    if tau.shape[0] <= width:
        chattering = np.ones(tau.shape[1])
    else:
        smooth = np.column_stack([np.convolve(tau[:, j], np.ones(width) / width, "valid")
                                  for j in range(tau.shape[1])])
        base = np.sum(np.abs(np.diff(smooth, axis=0)), axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            chattering = np.where(base > 0, variation / base,
                                  np.where(variation > 0, np.inf, 1.0))
    return [abs_e[i, range(e.shape[1])], np.sqrt(np.mean(e**2, axis=0)),
            np.max(np.abs(tau), axis=0), time[i], variation, chattering]


def _times(kind: str, m: int, rng) -> np.ndarray:
    t = np.arange(m) * 1e-3
    if kind == "jump":  # 1 ms steps, then 0.1 s: the median decides the window
        t[m // 2:] = 2.0 + np.arange(m - m // 2) * 0.1
    if kind == "random":
        t = np.cumsum(rng.random(m) * 2e-3)
    if kind == "nan":
        t[m // 3] = np.nan
    return t


@pytest.mark.parametrize("kind", ["regular", "jump", "random", "nan"])
@pytest.mark.parametrize("m, n", [(3001, 1), (1200, 2), (2, 1), (15, 3)])
def test_metrics_are_their_definitions_bit_for_bit(kind, m, n):
    rng = np.random.default_rng(m + n)
    table = rng.standard_normal((m, 3 * n + 4))  # signals are columns of one table
    if m > 10:
        table[m // 2, 0] = np.nan  # a NaN error counts as the worst
        table[m // 3, 2 * n] = np.nan  # a NaN torque: NaN figures, no division by it
    time = _times(kind, m, rng)
    q_d, q, tau = table[:, :n], table[:, n:2 * n], table[:, 2 * n:3 * n]
    metrics = tracking_metrics(time, q_d, q, tau)
    got = [metrics.max_abs_error_deg, metrics.rms_error_deg, metrics.max_abs_torque,
           metrics.t_max_error, metrics.torque_variation, metrics.torque_chattering]
    for value, expected in zip(got, _definition(time, q_d, q, tau), strict=True):
        np.testing.assert_array_equal(np.array(value), expected)  # NaN where NaN


def test_a_smooth_torque_does_not_chatter_and_an_oscillating_one_does():
    time = np.arange(2001) * 1e-3
    smooth = np.sin(2 * np.pi * time)[:, None]
    fast = smooth + 0.5 * np.sign(np.sin(2 * np.pi * 250 * time))[:, None]  # 250 Hz
    zero = np.zeros_like(smooth)
    calm, chattering = (tracking_metrics(time, zero, zero, tau).torque_chattering[0]
                        for tau in (smooth, fast))
    assert calm == pytest.approx(1.0, abs=0.05)
    assert chattering > 20
