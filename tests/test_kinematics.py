"""Kinematics of the 2-DOF arm and the circle reference of Fig. 11."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.experiment import kinematics
from tdcim_cosim.experiment.trajectories.circle import CircleTrajectory

L = np.array([0.35, 0.29])


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_round_trips_through_forward_to_1e_12_m(elbow):
    circle = CircleTrajectory(elbow=elbow)
    for t in np.linspace(0.0, 4.0, 41):
        p, _, _ = circle.cartesian(t)
        q = kinematics.inverse(p, L, elbow)
        assert np.sign(q[1]) == (1 if elbow == "up" else -1)
        assert_allclose(kinematics.forward(q, L), p, rtol=0, atol=1e-12)


def test_joint_velocities_and_accelerations_are_the_derivatives_of_the_angles():
    circle = CircleTrajectory()
    h = 1e-5
    for t in (0.3, 1.1, 2.0, 3.7):
        q, qd, qdd = circle.sample(t)
        qp, qdp, _ = circle.sample(t + h)
        qm, qdm, _ = circle.sample(t - h)
        assert_allclose((qp - qm) / (2 * h), qd, rtol=0, atol=1e-8)
        assert_allclose((qdp - qdm) / (2 * h), qdd, rtol=0, atol=1e-7)


def test_circle_has_the_paper_radius_starts_at_rest_and_closes():
    circle = CircleTrajectory()
    for t in np.linspace(0, 4, 17):
        p, _, _ = circle.cartesian(t)
        assert np.hypot(*(p - circle.centre)) == pytest.approx(0.010, abs=1e-15)
    _, qd0, qdd0 = circle.sample(0.0)
    assert_allclose(qd0, 0.0, atol=1e-15)
    assert_allclose(qdd0, 0.0, atol=1e-15)
    assert_allclose(circle.cartesian(4.0)[0], circle.cartesian(0.0)[0], atol=1e-15)


def test_both_joint_velocities_cross_zero_during_the_circle():
    events = CircleTrajectory().events(4.0)
    joints = {i for _, i in events}
    assert joints == {0, 1}
    assert all(0.0 < t < 4.0 for t, _ in events)
    for t, i in events:
        assert abs(CircleTrajectory().sample(t)[1][i]) < 1e-9


def test_unreachable_circle_is_refused_with_the_workspace_named():
    with pytest.raises(ValueError, match="leaves the workspace"):
        CircleTrajectory(centre=(0.63, 0.0))
    with pytest.raises(ValueError, match="out of reach"):
        kinematics.inverse(np.array([0.7, 0.0]), L)
