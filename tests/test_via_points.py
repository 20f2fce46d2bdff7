"""The via_points reference: quintic segments per joint, at rest at each via point,
reversals exactly at the via points where the angles turn."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.experiment.trajectories import ViaPoints, trajectory_class

JOINTS = [{"t": [0.0, 1.0, 2.0, 3.0], "q": [0.0, 0.5, -0.25, -0.1]},
          {"t": [0.5, 1.7, 2.5], "q": [1.0, 0.2, 0.2], "qd": [0.0, 0.0, 0.0]}]


def test_registered_and_through_the_via_points():
    assert trajectory_class("via_points") is ViaPoints
    tr = ViaPoints(joints=JOINTS)
    for j, joint in enumerate(JOINTS):
        q, qd, qdd = tr.sample_times(np.array(joint["t"]))
        assert_allclose(q[:, j], joint["q"], atol=1e-15)
        assert_allclose(qd[:, j], 0.0, atol=1e-12)
        assert_allclose(qdd[:, j], 0.0, atol=1e-9)


def test_derivatives_are_consistent_and_held_outside():
    tr = ViaPoints(joints=JOINTS)
    t = np.linspace(-0.5, 3.5, 40001)
    q, qd, qdd = tr.sample_times(t)
    inside = (t > 0.6) & (t < 2.4)
    assert_allclose(np.gradient(q, t, axis=0)[inside], qd[inside], atol=1e-6)
    assert_allclose(np.gradient(qd, t, axis=0)[inside], qdd[inside], atol=3e-3)  # jerk steps
    assert_allclose(q[t < 0.0, 0], 0.0) and np.all(qd[t > 3.0, 0] == 0.0)
    assert_allclose(q[t > 2.5, 1], 0.2)


def test_reversals_at_the_turning_via_points_only():
    """Joint 1 turns at 1 s and 2 s; joint 2 comes to rest at 1.7 s and stays (no
    reversal)."""
    events = ViaPoints(joints=JOINTS).events(3.5)
    assert [(round(t, 9), j) for t, j in events] == [(1.0, 0), (2.0, 0)]


@pytest.mark.parametrize(("joints", "message"), [
    ([], "one entry"),
    ([{"t": [0.0], "q": [0.0]}], "at least 2 times"),
    ([{"t": [0.0, 1.0], "q": [0.0]}], "same length"),
    ([{"t": [1.0, 0.0], "q": [0.0, 1.0]}], "increase strictly"),
    ([{"t": [0.0, 1.0], "x": [0.0, 1.0]}], "expected keys t, q"),
], ids=["empty", "one-point", "lengths", "order", "keys"])
def test_bad_via_points(joints, message):
    with pytest.raises(ValueError, match=message):
        ViaPoints(joints=joints)
