"""Reference trajectories evaluated at many instants at once (``sample_times``) and the
reference block that evaluates them ahead of the master."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import polynomial as poly
from numpy.testing import assert_allclose
from scipy.interpolate import CubicSpline

from tdcim_cosim.errors import BlockError
from tdcim_cosim.experiment import kinematics
from tdcim_cosim.experiment.trajectories import CircleTrajectory, PaperRamp, Polynomial, Table
from tdcim_cosim.experiment.trajectories.base import Trajectory
from tdcim_cosim.master.blocks import TrajectoryBlock

L = 1e-3


def test_paper_ramp_equals_the_formula():
    ramp = PaperRamp(acceleration=[1.0, -2.0], t_cross=[1.0, 0.3], q0=[0.1, 0.2])
    t = np.array([0.0, 0.25, 1.0, 3.7])
    a, tc, q0 = np.array([1.0, -2.0]), np.array([1.0, 0.3]), np.array([0.1, 0.2])
    q_d, qd_d, qdd_d = ramp.sample_times(t)
    assert_allclose(q_d, q0 + 0.5 * a * (t[:, None] - tc) ** 2, rtol=1e-15)
    assert_allclose(qd_d, a * (t[:, None] - tc), rtol=1e-15)
    assert_allclose(qdd_d, np.broadcast_to(a, (4, 2)), rtol=0)


def test_polynomial_matches_numpy_polyval_exactly():
    coefficients = [[0.1, 0.2, 0.3, 0.4], [1.0, -1.0]]
    traj = Polynomial(coefficients=coefficients)
    for t in (0.0, 0.37, 2.5):
        q_d, qd_d, qdd_d = traj.sample(t)
        for j, c in enumerate(coefficients):
            assert q_d[j] == poly.polyval(t, c)
            assert qd_d[j] == poly.polyval(t, poly.polyder(c))
            assert qdd_d[j] == poly.polyval(t, poly.polyder(c, 2))


def _table(tmp_path) -> Table:
    t = np.linspace(0.0, 1.0, 11)
    rows = np.column_stack([t, np.sin(t), t**2])
    path = tmp_path / "ref.csv"
    path.write_text("t,q1,q2\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return Table(file=path)


@pytest.fixture(params=["paper_ramp", "polynomial", "circle", "table"])
def trajectory(request, tmp_path) -> Trajectory:
    return {"paper_ramp": lambda: PaperRamp(acceleration=[1.0, -0.5], t_cross=[0.4, 0.6]),
            "polynomial": lambda: Polynomial(coefficients=[[0.1, 0.2, -0.3], [1.0]]),
            "circle": lambda: CircleTrajectory(period=1.0),
            "table": lambda: _table(tmp_path)}[request.param]()


def test_sample_times_gives_sample_at_every_time(trajectory):
    """A batch of times gives what each time gives alone (``sample`` is one row of a
    batch of one): the vectorised code keeps rows apart."""
    t = np.array([0.0, 0.0005, 0.3, 0.5, 0.999, 1.0, 1.7])  # the table and circle end at 1 s
    q_d, qd_d, qdd_d = trajectory.sample_times(t)
    assert q_d.shape == qd_d.shape == qdd_d.shape == (t.size, trajectory.n)
    for i, ti in enumerate(t):
        q1, qd1, qdd1 = trajectory.sample(float(ti))
        assert_allclose(np.stack([q_d[i], qd_d[i], qdd_d[i]]), np.stack([q1, qd1, qdd1]),
                        rtol=1e-14, atol=1e-14)


def test_circle_joint_motion_gives_the_cartesian_motion_back():
    """Independent of the closed-form inverse: forward kinematics of q_d is the circle
    point, J(q) qd_d its velocity and J(q) qdd_d + Jdot(q, qd_d) qd_d its acceleration."""
    circle = CircleTrajectory(period=1.0)
    t = np.linspace(0.0, 1.2, 61)
    q_d, qd_d, qdd_d = circle.sample_times(t)
    p, v, a = circle.cartesian(t)
    lengths = circle.l
    for i in range(t.size):
        J = kinematics.jacobian(q_d[i], lengths)
        assert_allclose(kinematics.forward(q_d[i], lengths), p[i], rtol=0, atol=1e-13)
        assert_allclose(J @ qd_d[i], v[i], rtol=0, atol=1e-13)
        assert_allclose(J @ qdd_d[i] + kinematics.jacobian_dot(q_d[i], qd_d[i], lengths)
                        @ qd_d[i], a[i], rtol=0, atol=1e-12)


def test_table_is_scipys_cubic_spline_of_the_file(tmp_path):
    table = _table(tmp_path)
    data = np.loadtxt(table.file, delimiter=",", skiprows=1)
    spline = CubicSpline(data[:, 0], data[:, 1:], axis=0)
    t = np.linspace(0.0, 1.0, 37)
    q_d, qd_d, qdd_d = table.sample_times(t)
    assert_allclose(q_d, spline(t), rtol=1e-14, atol=1e-15)
    assert_allclose(qd_d, spline(t, 1), rtol=1e-14, atol=1e-14)
    assert_allclose(qdd_d, spline(t, 2), rtol=1e-13, atol=1e-13)


def test_table_holds_the_end_values_at_rest(tmp_path):
    table = _table(tmp_path)
    q_d, qd_d, qdd_d = table.sample_times(np.array([-0.5, 2.0]))
    assert_allclose(q_d, [[0.0, 0.0], [np.sin(1.0), 1.0]], atol=1e-12)
    assert np.all(qd_d == 0.0) and np.all(qdd_d == 0.0)


class _OnlySample(Trajectory):
    """A user trajectory that implements ``sample`` alone."""

    n = 2

    def sample(self, t):
        return np.array([t, 2 * t]), np.array([1.0, 2.0]), np.zeros(2)


def test_a_trajectory_with_sample_alone_gets_sample_times():
    q_d, qd_d, _ = _OnlySample().sample_times(np.array([0.0, 0.5]))
    assert q_d.tolist() == [[0.0, 0.0], [0.5, 1.0]]
    assert qd_d.tolist() == [[1.0, 2.0], [1.0, 2.0]]


def test_reference_block_gives_the_trajectory_at_every_master_instant():
    """Over three chunks of evaluation ahead, at t_k = t0 + k L as the master computes it,
    the block's outputs are sample(t_k) (to round-off of the vectorised evaluation); a
    call at another time is evaluated at that time."""
    circle = CircleTrajectory(period=1.0)
    block = TrajectoryBlock("ref", circle, chunk=400)
    block.bind(L)
    t0 = 0.3
    worst = 0.0
    for k in range(1001):
        t = t0 + k * L
        block.do_step(t)
        expected = np.concatenate(circle.sample(t))
        got = np.concatenate([block.outputs[p] for p in ("q_d", "qd_d", "qdd_d")])
        worst = max(worst, float(np.max(np.abs(got - expected))))
    assert worst < 1e-13
    block.do_step(0.123456)
    assert_allclose(block.outputs["q_d"], circle.sample(0.123456)[0], rtol=1e-14)
    block.do_step(t0 + 1001 * L)  # back on the grid
    assert_allclose(block.outputs["qd_d"], circle.sample(t0 + 1001 * L)[1], rtol=1e-14)


def test_reference_block_follows_the_time_it_is_called_with():
    """Called at the chunk's first instant again (a rerun without bind), or off the grid,
    the block does not hand out the row it expected next."""
    ramp = PaperRamp(acceleration=2.0, t_cross=0.0)
    block = TrajectoryBlock("ref", ramp, chunk=10)
    block.bind(L)
    for t in (0.0, 0.001, 0.002, 0.0, 0.0105, 0.5):
        block.do_step(t)
        assert block.outputs["qd_d"].tolist() == pytest.approx([2.0 * t], abs=1e-15)


class _FailsLater(_OnlySample):
    def sample(self, t):
        if t >= 0.002:
            raise ValueError("no data beyond 2 ms")
        return super().sample(t)


def test_a_trajectory_that_raises_gives_a_block_error_naming_it():
    block = TrajectoryBlock("ref", _FailsLater(), chunk=1)
    block.bind(L)
    block.do_step(0.0)
    block.do_step(0.001)
    with pytest.raises(BlockError, match=r"trajectory _FailsLater: sample_times raised "
                       r"ValueError: no data beyond 2 ms \(test_trajectories.py:\d+\)") as err:
        block.do_step(0.002)
    assert err.value.time == 0.002  # a SimulationError: the run stops as failed, at 2 ms


class _WrongShape(_OnlySample):
    def sample_times(self, t):
        return np.zeros((t.size, 1)), np.zeros((t.size, 2)), np.zeros((t.size, 2))


def test_a_trajectory_of_the_wrong_shape_is_refused():
    block = TrajectoryBlock("ref", _WrongShape(), chunk=4)
    block.bind(L)
    with pytest.raises(BlockError, match=r"returned \[\(4, 1\), \(4, 2\), \(4, 2\)\], "
                                         r"expected 3 arrays of shape \(4, 2\)"):
        block.do_step(0.0)


def test_a_trajectory_failing_only_ahead_of_the_run_does_not_fail_it():
    """Evaluated 1000 instants ahead, a trajectory that raises from 2 ms on fails only
    when the master reaches 2 ms, not at the first call."""
    block = TrajectoryBlock("ref", _FailsLater(), chunk=1000)
    block.bind(L)
    block.do_step(0.0)
    block.do_step(0.001)
    assert block.outputs["q_d"].tolist() == [0.001, 0.002]
    with pytest.raises(BlockError, match="no data beyond 2 ms") as err:
        block.do_step(0.002)
    assert err.value.time == 0.002
