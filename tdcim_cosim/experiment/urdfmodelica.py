"""The Modelica reference model of a SerialArm FMU, generated from the same chain.

Like the built-ins' ``.mo`` files it describes what the FMU computes with MSL 4.0
components (MultiBody joints and bodies from the chain table, a Rotational drive per
revolute joint with rotor, gear and ``BearingFriction``, a Translational one per prismatic
joint with ``IdealGearR2T`` and ``SupportFriction``), declares the FMU's parameters,
inputs and outputs with the same names, shapes, units and defaults, and computes the
output M(q) with a function doing the composite rigid body algorithm over the same table.
It is not simulated here (no Modelica tool); ``tests/test_urdf_plant.py`` checks that it
parses and declares the FMU's interface. Load ``fmus/Link1DOF/Link1DOF.mo`` too (for
``Link1DOF.StribeckBearingFriction``).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from tdcim_cosim.experiment.urdf import Chain
from tdcim_cosim.experiment.urdfmodel import Variable

_SI = {"Time", "Position", "Velocity", "Acceleration", "Angle", "AngularVelocity",
       "AngularAcceleration", "Torque", "Force", "Mass", "MomentOfInertia",
       "RotationalDampingConstant", "TranslationalDampingConstant"}
_LOCAL_TYPES = {"TranslationalGearRatio": "rad/m", "MassLength": "kg.m"}

_DRIVES = '''  model RotationalDrive
    "Torque on the link side, geared rotor and joint friction, supported on the housing"
    parameter SI.MomentOfInertia Jm "Rotor inertia, motor side";
    parameter Real N "Gear ratio";
    parameter Real tau_c(min=0) "Coulomb friction torque";
    parameter Real d(min=0) "Viscous friction";
    parameter Real peak(min=1) "Break-away / Coulomb ratio";
    parameter Real w_stribeck(min=0) "Stribeck velocity, 0 = none";
    Modelica.Blocks.Interfaces.RealInput tau(unit="N.m") "Joint torque, link side";
    Modelica.Blocks.Interfaces.RealOutput tau_f(unit="N.m") "Friction torque";
    Modelica.Mechanics.Rotational.Interfaces.Flange_b axis "To Revolute.axis";
    Modelica.Mechanics.Rotational.Interfaces.Support support "To Revolute.support";
    Modelica.Mechanics.Rotational.Sources.Torque actuator(useSupport=true);
    Modelica.Mechanics.Rotational.Components.Inertia rotor(J=Jm);
    Modelica.Mechanics.Rotational.Components.IdealGear gear(ratio=N, useSupport=true);
    Modelica.Mechanics.Rotational.Sensors.TorqueSensor frictionTorque;
    Modelica.Mechanics.Rotational.Components.BearingFriction coulomb(
      tau_pos=[0, tau_c; 1, tau_c + d], peak=peak, useSupport=true) if w_stribeck <= 0;
    Link1DOF.StribeckBearingFriction stribeck(
      tau_c=tau_c, d=d, peak=peak, w_stribeck=w_stribeck, useSupport=true)
      if w_stribeck > 0;
  equation
    connect(tau, actuator.tau);
    connect(actuator.flange, axis);
    connect(actuator.support, support);
    connect(rotor.flange_b, gear.flange_a);
    connect(gear.flange_b, axis);
    connect(gear.support, support);
    connect(axis, frictionTorque.flange_a);
    connect(frictionTorque.flange_b, coulomb.flange_a);
    connect(coulomb.support, support);
    connect(frictionTorque.flange_b, stribeck.flange_a);
    connect(stribeck.support, support);
    tau_f = frictionTorque.tau;
  end RotationalDrive;

  model TranslationalDrive
    "Force on the link side, rotor through a rack (ratio N [rad/m]) and joint friction
     (SupportFriction: Coulomb, viscous, break-away; no Stribeck decay)"
    parameter SI.MomentOfInertia Jm "Rotor inertia, motor side";
    parameter Real N "Gear ratio [rad/m]";
    parameter Real tau_c(min=0) "Coulomb friction force";
    parameter Real d(min=0) "Viscous friction";
    parameter Real peak(min=1) "Break-away / Coulomb ratio";
    parameter Real w_stribeck(min=0) "Not represented for prismatic joints";
    Modelica.Blocks.Interfaces.RealInput tau(unit="N") "Joint force, link side";
    Modelica.Blocks.Interfaces.RealOutput tau_f(unit="N") "Friction force";
    Modelica.Mechanics.Translational.Interfaces.Flange_b axis "To Prismatic.axis";
    Modelica.Mechanics.Translational.Interfaces.Support support "To Prismatic.support";
    Modelica.Mechanics.Translational.Sources.Force actuator(useSupport=true);
    Modelica.Mechanics.Rotational.Components.Inertia rotor(J=Jm);
    Modelica.Mechanics.Rotational.Components.IdealGearR2T gear(ratio=N);
    Modelica.Mechanics.Translational.Sensors.ForceSensor frictionForce;
    Modelica.Mechanics.Translational.Components.SupportFriction coulomb(
      f_pos=[0, tau_c; 1, tau_c + d], peak=peak);
  equation
    connect(tau, actuator.f);
    connect(actuator.flange, axis);
    connect(actuator.support, support);
    connect(rotor.flange_b, gear.flangeR);
    connect(gear.flangeT, axis);
    connect(axis, frictionForce.flange_a);
    connect(frictionForce.flange_b, coulomb.flange_a);
    connect(coulomb.flange_b, support);
    tau_f = frictionForce.f;
  end TranslationalDrive;

  function massMatrix "M(q) by the composite rigid body algorithm in the base frame"
    input Integer kind[:] "0 revolute, 1 prismatic";
    input Real axis[size(kind, 1), 3];
    input Real R[size(kind, 1), 3, 3];
    input Real p[size(kind, 1), 3];
    input Real mass[size(kind, 1)];
    input Real com[size(kind, 1), 3];
    input Real inertia[size(kind, 1), 3, 3];
    input Real armature[size(kind, 1)];
    input Real tipP[3];
    input Real mPayload;
    input Real q[size(kind, 1)];
    output Real M[size(kind, 1), size(kind, 1)];
  protected
    Integer n = size(kind, 1);
    Real Rw[size(kind, 1), 3, 3];
    Real pw[size(kind, 1), 3];
    Real z[size(kind, 1), 3];
    Real c[size(kind, 1), 3];
    Real Rp[3, 3];
    Real pp[3];
    Real Ro[3, 3];
    Real K[3, 3];
    Real tip[3];
    Real Km;
    Real Kh[3];
    Real KI[3, 3];
    Real w[3];
    Real v[3];
    Real ang[3];
    Real lin[3];
    Real wi[3];
    Real vi[3];
  algorithm
    Rp := identity(3);
    pp := zeros(3);
    for i in 1:n loop
      Ro := Rp*R[i, :, :];
      z[i, :] := Ro*axis[i, :];
      K := skew(axis[i, :]);
      if kind[i] == 0 then
        Rw[i, :, :] := Ro*(identity(3) + sin(q[i])*K + (1 - cos(q[i]))*K*K);
        pw[i, :] := pp + Rp*p[i, :];
      else
        Rw[i, :, :] := Ro;
        pw[i, :] := pp + Rp*p[i, :] + z[i, :]*q[i];
      end if;
      c[i, :] := pw[i, :] + Rw[i, :, :]*com[i, :];
      Rp := Rw[i, :, :];
      pp := pw[i, :];
    end for;
    tip := pp + Rp*tipP;
    Km := mPayload;
    Kh := mPayload*tip;
    KI := mPayload*((tip*tip)*identity(3) - matrix(tip)*transpose(matrix(tip)));
    for j in n:-1:1 loop
      Km := Km + mass[j];
      Kh := Kh + mass[j]*c[j, :];
      KI := KI + Rw[j, :, :]*inertia[j, :, :]*transpose(Rw[j, :, :])
        + mass[j]*((c[j, :]*c[j, :])*identity(3) - matrix(c[j, :])*transpose(matrix(c[j, :])));
      if kind[j] == 0 then
        w := z[j, :];
        v := cross(pw[j, :], z[j, :]);
      else
        w := zeros(3);
        v := z[j, :];
      end if;
      lin := Km*v + cross(w, Kh);
      ang := KI*w + cross(Kh, v);
      for i in 1:j loop
        if kind[i] == 0 then
          wi := z[i, :];
          vi := cross(pw[i, :], z[i, :]);
        else
          wi := zeros(3);
          vi := z[i, :];
        end if;
        M[i, j] := wi*ang + vi*lin;
        M[j, i] := M[i, j];
      end for;
      M[j, j] := M[j, j] + armature[j];
    end for;
  end massMatrix;
'''


def _num(x: float) -> str:
    return repr(float(x))


def _array(values: Iterable) -> str:
    a = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, float)
    if a.ndim == 1:
        return "{" + ", ".join(_num(x) for x in a) + "}"
    return "{" + ", ".join(_array(row) for row in a) + "}"


def _type(declared: str | None) -> str:
    if declared is None:
        return "Real"
    return f"SI.{declared}" if declared in _SI else declared


def _parameters(variables: list[Variable]) -> list[str]:
    """One declaration per parameter array (the FMU's names without the index)."""
    groups: dict[str, list[Variable]] = {}
    for v in variables:
        if v.causality == "parameter":
            groups.setdefault(v.name.split("[")[0], []).append(v)
    lines = []
    for base, vs in groups.items():
        scalar = len(vs) == 1 and "[" not in vs[0].name
        shape = "" if scalar else f"[{len(vs)}]"
        default = _num(vs[0].start) if scalar else _array([v.start for v in vs])
        text = vs[0].description.split(" of joint")[0]
        lines.append(f"  parameter {_type(vs[0].declared)} {base}{shape} = {default} "
                     f'"{text}";')
    return lines


def _unit_modifier(units: list[str], shape: str) -> str:
    if not shape:
        return f'(unit="{units[0]}")'
    if len(set(units)) == 1:
        return f'(each unit="{units[0]}")'
    return "(unit=" + _array_text(units) + ")"


def _array_text(items: list[str]) -> str:
    return "{" + ", ".join(f'"{u}"' for u in items) + "}"


def _ports(variables: list[Variable], units_of) -> list[str]:
    groups: dict[str, list[Variable]] = {}
    for v in variables:
        if v.causality in ("input", "output"):
            groups.setdefault(v.name.split("[")[0], []).append(v)
    lines = []
    for base, vs in groups.items():
        n = len(vs)
        if "[" not in vs[0].name:
            shape = ""
        elif base == "M":
            k = int(round(n**0.5))
            shape = f"[{k}, {k}]"
        else:
            shape = f"[{n}]"
        kind = "Input" if vs[0].causality == "input" else "Output"
        if vs[0].type == "Int32":
            lines.append(f"  Modelica.Blocks.Interfaces.Integer{kind} {base}{shape};")
            continue
        modifier = _unit_modifier([units_of(v.declared) for v in vs], shape)
        lines.append(f"  Modelica.Blocks.Interfaces.Real{kind} {base}{shape}{modifier};")
    return lines


def modelica_model(ident: str, chain: Chain, variables: list[Variable], units_of) -> str:
    """The ``.mo`` text; ``units_of(declared type) -> unit``."""
    n = chain.n
    kinds = [0 if j.kind == "revolute" else 1 for j in chain.joints]
    parts = [f"within ;\nmodel {ident}",
             f'  "Reference description of the {ident} FMU, generated from the URDF of '
             f'{chain.robot} ({chain.base} -> {chain.tip})"',
             "  /*",
             "   * Generated by tdcim_cosim/experiment/urdfmodelica.py from the chain table",
             "   * of the FMU (fmus/SerialArm/dynamics.h); not compiled in this project.",
             "   * MSL 4.0; load fmus/Link1DOF/Link1DOF.mo too. M is computed by the",
             "   * composite rigid body algorithm (massMatrix) as in the C model; the",
             "   * stick/slip of the joints is MSL's friction logic on the coupled system.",
             "   * h_max exists only in the C model.",
             "   */",
             "  import SI = Modelica.Units.SI;",
             *(f"  type {t} = Real(unit=\"{u}\");" for t, u in _LOCAL_TYPES.items()),
             _DRIVES.rstrip("\n"),
             *_parameters(variables),
             *_ports(variables, units_of),
             "  inner Modelica.Mechanics.MultiBody.World world(g=gNorm, n=gDirection);"]
    for i, j in enumerate(chain.joints, start=1):
        R, p = j.origin.R, j.origin.p
        parts.append(f"  Modelica.Mechanics.MultiBody.Parts.FixedRotation origin{i}(r="
                     f"{_array(p)}, rotationType=Modelica.Mechanics.MultiBody.Types."
                     f"RotationTypes.TwoAxesVectors, n_x={_array(R[:, 0])}, "
                     f"n_y={_array(R[:, 1])});")
        joint = "Revolute" if j.kind == "revolute" else "Prismatic"
        state = ("phi", "w") if j.kind == "revolute" else ("s", "v")
        parts.append(f"  Modelica.Mechanics.MultiBody.Joints.{joint} joint{i}(n="
                     f"{_array(j.axis)}, useAxisFlange=true, {state[0]}(start=q_start[{i}], "
                     f"fixed=true), {state[1]}(start=qd_start[{i}], fixed=true));")
        I = j.body.inertia
        parts.append(f"  Modelica.Mechanics.MultiBody.Parts.Body body{i}(m={_num(j.body.mass)}, "
                     f"r_CM={_array(j.body.com)}, I_11={_num(I[0, 0])}, I_22={_num(I[1, 1])}, "
                     f"I_33={_num(I[2, 2])}, I_21={_num(I[1, 0])}, I_31={_num(I[2, 0])}, "
                     f"I_32={_num(I[2, 1])});")
        drive = "RotationalDrive" if j.kind == "revolute" else "TranslationalDrive"
        parts.append(f"  {drive} drive{i}(Jm=Jm[{i}], N=N[{i}], tau_c=tau_c[{i}], d=d[{i}], "
                     f"peak=peak[{i}], w_stribeck=w_stribeck[{i}]);")
    tip = chain.tip_frame
    parts += [f"  Modelica.Mechanics.MultiBody.Parts.FixedRotation tipFrame(r={_array(tip.p)}, "
              "rotationType=Modelica.Mechanics.MultiBody.Types.RotationTypes.TwoAxesVectors, "
              f"n_x={_array(tip.R[:, 0])}, n_y={_array(tip.R[:, 1])});",
              "  Modelica.Mechanics.MultiBody.Parts.Body payload(m=m_payload, r_CM={0, 0, 0});",
              "protected",
              "  final parameter Real gNorm = sqrt(g*g);",
              "  final parameter Real gDirection[3] = if gNorm > 0 then g/gNorm else {0, 0, -1};",
              f"  final parameter Integer kind[{n}] = {{{', '.join(map(str, kinds))}}};",
              f"  final parameter Real axis[{n}, 3] = {_array([j.axis for j in chain.joints])};",
              f"  final parameter Real R[{n}, 3, 3] = "
              f"{_array(np.array([j.origin.R for j in chain.joints]))};",
              f"  final parameter Real p[{n}, 3] = {_array([j.origin.p for j in chain.joints])};",
              f"  final parameter Real mass[{n}] = {_array([j.body.mass for j in chain.joints])};",
              f"  final parameter Real com[{n}, 3] = "
              f"{_array([j.body.com for j in chain.joints])};",
              f"  final parameter Real inertia[{n}, 3, 3] = "
              f"{_array(np.array([j.body.inertia for j in chain.joints]))};",
              "equation",
              "  connect(world.frame_b, origin1.frame_a);"]
    for i, j in enumerate(chain.joints, start=1):
        nxt = f"origin{i + 1}.frame_a" if i < n else "tipFrame.frame_a"
        state = ("phi", "w", "a") if j.kind == "revolute" else ("s", "v", "a")
        parts += [f"  connect(origin{i}.frame_b, joint{i}.frame_a);",
                  f"  connect(joint{i}.frame_b, body{i}.frame_a);",
                  f"  connect(joint{i}.frame_b, {nxt});",
                  f"  connect(drive{i}.axis, joint{i}.axis);",
                  f"  connect(drive{i}.support, joint{i}.support);",
                  f"  connect(tau[{i}], drive{i}.tau);",
                  f"  q[{i}] = joint{i}.{state[0]};",
                  f"  qd[{i}] = joint{i}.{state[1]};",
                  f"  qdd[{i}] = joint{i}.{state[2]};",
                  f"  tau_f[{i}] = drive{i}.tau_f;"]
    parts += ["  connect(tipFrame.frame_b, payload.frame_a);",
              f"  for i in 1:{n} loop",
              "    mode[i] = if qd[i] > 0 then 1 elseif qd[i] < 0 then -1 else 0;",
              "  end for;",
              "  x = tipFrame.frame_b.r_0[1];",
              "  y = tipFrame.frame_b.r_0[2];",
              "  z = tipFrame.frame_b.r_0[3];",
              f"  M = massMatrix(kind, axis, R, p, mass, com, inertia, {{Jm[i]*N[i]^2 for i in "
              f"1:{n}}}, {_array(tip.p)}, m_payload, q);",
              "  annotation (experiment(StopTime=4, Interval=0.001));",
              f"end {ident};", ""]
    return "\n".join(parts)
