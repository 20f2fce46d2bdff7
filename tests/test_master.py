"""The master on the real Link1DOF FMU (FMI 2 and 3): slaves, system checks, the
fixed-step execution (ZOH, Gauss-Seidel and Jacobi, observers, manipulators) and how
runs stop."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.errors import FMUError
from tdcim_cosim.master.blocks import Block
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.observers import Bound, DivergenceGuard, Recorder
from tdcim_cosim.master.slave import FMUCallError, FMUModel, FMUWarning
from tdcim_cosim.master.system import Connection, SystemDescription, SystemDescriptionError

L = 1e-3
FMI = [pytest.param(2, id="fmi2"), pytest.param(3, id="fmi3")]
PORTS = {"tau": ["tau"], "q": ["q"], "qd": ["qd"], "qdd": ["qdd"], "tau_f": ["tau_f"],
         "mode": ["mode"]}
FRICTIONLESS = {"tau_c": 0.0}  # J = m lc^2 = 1 kg.m2, linear plant


class Constant(Block):
    """tau = value [N.m]; its input q is only there to be connected."""

    def __init__(self, name="ctrl", value=1.0, n=1):
        super().__init__(name, inputs={"q": n}, outputs={"tau": n})
        self.value = value

    def bind(self, period):
        self.outputs["tau"][...] = self.value

    def do_step(self, t):
        pass


class Passthrough(Block):
    def __init__(self, name, n=1):
        super().__init__(name, inputs={"u": n}, outputs={"y": n})

    def do_step(self, t):
        self.outputs["y"][...] = self.inputs["u"]


@pytest.fixture(params=FMI)
def model(request, link1dof_fmu):
    with FMUModel(link1dof_fmu[request.param]) as m:
        yield m


def _constant_torque_system(model, value=1.0, parameters=FRICTIONLESS):
    d = SystemDescription()
    d.add_slave("plant", model, ports=PORTS, parameters=parameters)
    d.add_block(Constant(value=value))
    d.connect("ctrl.q <- plant.q")
    d.connect("plant.tau <- ctrl.tau")
    return d


# -- slaves -------------------------------------------------------------------------------

def test_slave_steps_an_exact_zero_order_hold(model):
    """Frictionless, J = 1: constant torque over each step gives q = q0 + qd0 t + tau t^2/2
    exactly at the communication points (the FMU's inner steps integrate exactly)."""
    slave = model.instantiate("plant")
    slave.setup(parameters={**FRICTIONLESS, "q_start": 0.5, "qd_start": -1.0})
    out = slave.output_group({"q": ["q"], "qd": ["qd"], "mode": ["mode"]})
    tau = slave.input_port(["tau"])
    t = np.arange(1, 501) * L
    q = []
    for k in range(500):
        tau.write(np.array([2.0]))
        slave.do_step(k * L, L)
        out.read()
        q.append(out.values["q"][0])
    assert slave.time == pytest.approx(0.5)
    assert_allclose(q, 0.5 - t + t**2, rtol=0, atol=1e-12)
    assert out.values["qd"][0] == pytest.approx(-1.0 + 2.0 * 0.5, abs=1e-12)
    slave.close()
    slave.close()  # idempotent


def test_error_status_names_the_model_function_time_and_log(model):
    slave = model.instantiate("plant")
    with pytest.raises(FMUCallError, match=r"FMU 'Link1DOF' \(instance 'plant'\): "
                       r"fmi[23]Set(Real|Float64) returned Error at t = 0 s; FMU log: .*"
                       r"m = -1 refused") as info:
        slave.setup(parameters={"m": -1.0})
    assert info.value.time == 0.0
    slave.close()


def test_do_step_error_carries_the_time(model):
    slave = model.instantiate("plant")
    slave.setup()
    slave.do_step(0.0, L)
    with pytest.raises(FMUCallError, match=r"fmi[23]DoStep returned Error at t = 0.001 s"):
        slave.do_step(0.5, L)  # not the FMU's current time
    slave.close()


def test_unknown_variable_and_wrong_causality(model):
    slave = model.instantiate("plant")
    with pytest.raises(FMUError, match=r"has no variable 'torque'"):
        slave.output_port(["torque"])
    with pytest.raises(FMUError, match=r"'tau' is an input, not an output"):
        slave.output_port(["tau"])
    with pytest.raises(FMUError, match=r"'q' is an output .* cannot be set"):
        slave.set_value("q", 1.0)
    slave.close()


def test_missing_file_is_an_error(tmp_path):
    with pytest.raises(FMUError, match=r"no such file"):
        FMUModel(tmp_path / "nothing.fmu")


# -- system description -------------------------------------------------------------------

@pytest.mark.parametrize(("connections", "match"), [
    pytest.param(["ctrl.q <- plant.q", "plant.q <- ctrl.tau"],
                 r"plant.q <- ctrl.tau: must go from an output to an input", id="causality"),
    pytest.param(["ctrl.q <- plant.q", "plant.tau <- plant.q", "plant.tau <- ctrl.tau"],
                 r"plant.tau is already connected", id="twice"),
    pytest.param(["ctrl.q <- plant.angle"], r"slave 'plant' has no port 'angle'",
                 id="no-port"),
    pytest.param(["ctrl.q <- arm.q"], r"no element called 'arm'", id="no-element"),
    pytest.param(["plant.tau <- ctrl.tau"], r"input ctrl.q is not connected",
                 id="unconnected"),
    pytest.param(["ctrl.q <- plant.q", "plant.tau <- ctrl.tau", "ctrl.q <- plant.qd"],
                 r"ctrl.q is already connected", id="input-twice"),
])
def test_description_errors(model, connections, match):
    d = SystemDescription()
    d.add_slave("plant", model, ports=PORTS)
    d.add_block(Constant())
    with pytest.raises(SystemDescriptionError, match=match):
        for c in connections:
            d.connect(c)
        d.check()


def test_size_mismatch_and_algebraic_loop(model):
    d = SystemDescription()
    d.add_slave("plant", model, ports=PORTS)
    d.add_block(Constant(n=2))
    d.connect("ctrl.q <- plant.q")
    with pytest.raises(SystemDescriptionError, match=r"sizes differ \(plant.q has 1 values, "
                       r"ctrl.q 2\)"):
        d.check()
    loop = SystemDescription()
    loop.add_block(Passthrough("a"))
    loop.add_block(Passthrough("b"))
    loop.connect("a.u <- b.y")
    loop.connect("b.u <- a.y")
    with pytest.raises(SystemDescriptionError, match=r"algebraic loop"):
        loop.check()


def test_bad_port_variable_is_caught_when_built(model):
    d = SystemDescription()
    d.add_slave("plant", model, ports={"tau": ["tau"], "q": ["angle"]})
    with pytest.raises(SystemDescriptionError, match=r"port plant.q: FMU 'Link1DOF' has no "
                       r"variable 'angle'"):
        d.build()


def test_connection_syntax():
    c = Connection.parse(" plant.tau <-ctrl.tau ")
    assert str(c) == "plant.tau <- ctrl.tau"
    with pytest.raises(SystemDescriptionError, match=r"expected 'target.port <- source.port'"):
        Connection.parse("plant.tau = ctrl.tau")


def test_blocks_are_evaluated_in_dependency_order(model):
    d = SystemDescription()
    d.add_slave("plant", model, ports=PORTS, parameters=FRICTIONLESS)
    d.add_block(Passthrough("second"))
    d.add_block(Passthrough("first"))
    d.add_block(Constant("src", value=3.0))
    d.connect("src.q <- plant.q")
    d.connect("second.u <- first.y")
    d.connect("first.u <- src.tau")
    d.connect("plant.tau <- second.y")
    assert d.check() == ["src", "first", "second"]
    with d.build() as system:
        rec = Recorder(system, {"tau": "plant.tau", "qdd": "plant.qdd"})
        assert Execution(system, step=L, observers=[rec]).run(3).status == "ok"
    # the torque reaches the plant in the same step: qdd = 3 from the first step on
    assert_allclose(rec.recording().signals["tau"][:, 0], 3.0)
    assert_allclose(rec.recording().signals["qdd"][1:, 0], 3.0)


# -- execution ----------------------------------------------------------------------------

def _two_plants(model, *connections):
    """plant1 driven by tau = 2 N.m from q1 = 1 rad; plant2's torque input declared in rad
    (an angle into a torque input is refused unless the mapping says so: with a warning).
    plant2 is added first: the stepping order comes from the connections."""
    d = SystemDescription()
    d.add_slave("plant2", model, ports=PORTS, parameters=FRICTIONLESS, units={"tau": ["rad"]})
    d.add_slave("plant1", model, ports=PORTS, parameters={**FRICTIONLESS, "q_start": 1.0},
                units={"tau": ["rad"]})
    d.add_block(Constant(value=2.0))
    d.connect("ctrl.q <- plant1.q")
    for c in connections:
        d.connect(c)
    return d


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss_seidel"])
def test_slave_to_slave_connection(model, algorithm):
    """plant2.tau <- plant1.q. Jacobi: plant 2 gets plant 1's angle at t_k (read before
    the step), held over [t_k, t_k+1). Gauss-Seidel: plant 1 is stepped first and plant 2
    gets its angle at t_k+1; the record shows the value held over [t_k, t_k+1) (the last
    point, with no step after it, keeps the last step's)."""
    d = _two_plants(model, "plant1.tau <- ctrl.tau", "plant2.tau <- plant1.q")
    n = 200
    with pytest.warns(FMUWarning, match="declares 'tau' in 'N.m', the mapping says 'rad'"), \
            d.build(algorithm=algorithm) as system:
        assert [s.name for s in system.slave_steps()] == (
            ["plant2", "plant1"] if algorithm == "jacobi" else ["plant1", "plant2"])
        rec = Recorder(system, {"q1": "plant1.q", "tau2": "plant2.tau", "q2": "plant2.q"})
        assert Execution(system, step=L, observers=[rec]).run(n).status == "ok"
    r = rec.recording()
    q1 = 1.0 + (r.time**2)  # tau = 2, J = 1
    held = q1 if algorithm == "jacobi" else np.append(q1[1:], q1[-1])
    assert_allclose(r.signals["q1"][:, 0], q1, atol=1e-12)
    assert_allclose(r.signals["tau2"][:, 0], held, atol=1e-12)
    # plant 2 is a double integrator driven by the held value
    qd2 = np.concatenate([[0.0], np.cumsum(held[:-1]) * L])
    q2 = np.concatenate([[0.0], np.cumsum(qd2[:-1] * L + 0.5 * held[:-1] * L**2)])
    assert_allclose(r.signals["q2"][:, 0], q2, atol=1e-12)


def test_loop_of_slaves_is_refused_under_gauss_seidel_and_runs_under_jacobi(model):
    d = _two_plants(model, "plant1.tau <- plant2.q", "plant2.tau <- plant1.q")
    with pytest.warns(FMUWarning, match="the mapping says 'rad'"):
        with pytest.raises(SystemDescriptionError, match=(
                r"^loop of FMU -> FMU connections plant[12] -> plant[12] -> plant[12] "
                r"\(plant1.tau <- plant2.q, plant2.tau <- plant1.q\): Gauss-Seidel .* "
                r"\(algorithm: jacobi\)$")):
            d.build()
        with d.build(algorithm="jacobi") as system:
            rec = Recorder(system, {"q1": "plant1.q", "q2": "plant2.q"})
            assert Execution(system, step=L, observers=[rec]).run(10).status == "ok"
    with pytest.raises(SystemDescriptionError, match=r"algorithm: expected one of "
                       r"\['gauss_seidel', 'jacobi'\], got 'seidel'"):
        d.slave_order("seidel")


def test_recorder_and_time_grid(model):
    with _constant_torque_system(model).build() as system:
        rec = Recorder(system, {"q": "plant.q", "mode": "plant.mode"})
        result = Execution(system, step=L, start_time=0.0, observers=[rec]).run(1000)
    r = rec.recording()
    assert result.status == "ok" and result.points == len(r) == 1001
    assert_allclose(r.time, np.arange(1001) * L, rtol=0, atol=0)  # t_k = t0 + k L
    assert r.signals["q"].shape == (1001, 1)
    assert set(np.unique(r.signals["mode"])) <= {-1.0, 0.0, 1.0}


class Disturbance:
    """A manipulator: adds 0.5 N.m to the torque from t = 0.1 s."""

    def before_step(self, k, t, system):
        if k >= 100:
            system.port("plant.tau")[...] += 0.5


class Interrupt:
    def before_step(self, k, t, system):
        if k == 300:
            raise KeyboardInterrupt


class NaNTorque:
    def before_step(self, k, t, system):
        if k == 250:
            system.port("plant.tau")[...] = np.nan


def test_manipulator_changes_the_applied_input(model):
    with _constant_torque_system(model).build() as system:
        rec = Recorder(system, {"tau": "plant.tau", "qdd": "plant.qdd"})
        Execution(system, step=L, observers=[rec], manipulators=[Disturbance()]).run(200)
    s = rec.recording().signals
    assert_allclose(s["tau"][:100, 0], 1.0)
    assert_allclose(s["tau"][100:, 0], 1.5)
    assert_allclose(s["qdd"][101:, 0], 1.5, rtol=1e-12)


def test_interrupt_keeps_the_data(model):
    with _constant_torque_system(model).build() as system:
        rec = Recorder(system, {"q": "plant.q"})
        result = Execution(system, step=L, observers=[rec], manipulators=[Interrupt()]).run(1000)
    assert result.status == "interrupted"
    assert result.failure.cause == "interrupted by the user"
    assert len(rec.recording()) == result.points == 300
    assert result.failure.time == pytest.approx(0.299)


def test_error_status_during_a_run_stops_it_cleanly(model):
    with _constant_torque_system(model).build() as system:
        rec = Recorder(system, {"tau": "plant.tau"})
        result = Execution(system, step=L, observers=[rec], manipulators=[NaNTorque()]).run(1000)
    assert result.status == "failed"
    assert "tau = nan refused" in result.failure.cause
    assert result.failure.time == pytest.approx(0.25)
    assert len(rec.recording()) == 251  # the point whose input the FMU refused is kept


def test_divergence_guard_catches_nan_before_the_slave_sees_it(model):
    with _constant_torque_system(model).build() as system:
        rec = Recorder(system, {"tau": "plant.tau"})
        guard = DivergenceGuard(system, bounds={"plant.tau": Bound("|tau|", np.inf, "N.m")})
        result = Execution(system, step=L, observers=[rec, guard],
                           manipulators=[NaNTorque()]).run(1000)
    assert result.status == "failed"
    assert result.failure.cause == "diverged: |tau| is nan (not finite)"
    assert result.failure.time == pytest.approx(0.25)
    assert np.isnan(rec.recording().signals["tau"][-1, 0])


def test_divergence_guard_bound(model):
    """tau = 100 N.m, J = 1: q = 50 t^2 passes 0.01 rad between t = 14 and 15 ms."""
    with _constant_torque_system(model, value=100.0).build() as system:
        rec = Recorder(system, {"q": "plant.q"})
        guard = DivergenceGuard(system, bounds={"plant.q": Bound("|q|", 0.01, "rad")})
        result = Execution(system, step=L, observers=[rec, guard]).run(1000)
    assert result.status == "failed"
    assert result.failure.time == pytest.approx(0.015)
    assert result.failure.cause == "diverged: |q| = 0.01125 rad reached the bound 0.01 rad"
    assert len(rec.recording()) == 16
