within ;
model Link1DOF
  "Reference description of the Link1DOF FMU: one link about a joint with bearing friction (paper Fig. 2)"
  /*
   * This model is the reference description of what fmus/Link1DOF (dynamics.c + src/arm.c)
   * computes; it is not compiled in this project (no Modelica tool). MSL 4.0.
   *
   *   J qdd + m g lc cos(q) + tau_f = tau,     J = Jc + m lc^2
   *
   * Mapping to the C model (names are the FMU's, fmus/VARIABLES.md):
   *   m, l, lc, Jc, g      Link1DOFParams; l is geometry only.
   *   link                 Inertia(J = Jc + m lc^2); q = link.phi from the +x axis, gravity
   *                        along -y gives the torque -m g lc cos(q) (source 'gravity').
   *   tau                  Torque source on the link; positive drives q forward.
   *   tau_c, d, peak       BearingFriction(tau_pos = [0, tau_c; 1, tau_c + d], peak = peak):
   *                        sliding friction sgn(w) (tau_c + d |w|) (the table is extrapolated
   *                        linearly past w = 1), break-away peak * tau_c. The C
   *                        JointFriction {tau_c, d, peak, w_stribeck = 0} is the same law.
   *   tau_f                friction torque, positive when it acts against forward motion
   *                        (= BearingFriction.tau, measured here by a TorqueSensor).
   *   mode                 -1 / 0 / 1. Differs from BearingFriction.mode at one instant:
   *                        MSL reports Stuck (0) while a joint starts to slide at w = 0
   *                        (startForward); the C model reports the new direction (+-1).
   *   q_start, qd_start    link.phi / link.w start values (fixed).
   *   J                    link.J, the 1x1 mass matrix M(q) (read by `tdcim-cosim stability`).
   *   h_max                only in the C model (largest inner RK4 step).
   *
   * Where the C model goes beyond BearingFriction: w_stribeck > 0. The sliding friction is
   *   sgn(w) (tau_c + (peak - 1) tau_c exp(-|w| / w_stribeck)) + d w,
   * which decays continuously from break-away to Coulomb; BearingFriction can only
   * approximate it by a table. StribeckBearingFriction below states it exactly on top of
   * MSL's stick/slip logic (PartialFriction) and is used when w_stribeck > 0. Note that
   * with w_stribeck = 0 the friction drops from peak tau_c to tau_c the moment the joint
   * breaks away (as in BearingFriction); with w_stribeck > 0 it does not jump.
   *
   * Numerics of the C model (no counterpart here, a Modelica tool handles events itself):
   * fixed inner RK4 steps of at most h_max within each communication step, velocity zero
   * crossings and break-away located by root finding inside the step, modes of all joints
   * decided together at each event (see fmus/src/arm.c).
   */
  import SI = Modelica.Units.SI;

  model StribeckBearingFriction
    "Bearing friction with exponential Stribeck decay from break-away to Coulomb (the C friction law)"
    extends Modelica.Mechanics.Rotational.Interfaces.PartialElementaryTwoFlangesAndSupport2;
    parameter SI.Torque tau_c(min=0) "Coulomb friction torque";
    parameter SI.RotationalDampingConstant d(min=0) "Viscous friction coefficient";
    parameter Real peak(min=1) "Break-away / Coulomb torque ratio";
    parameter SI.AngularVelocity w_stribeck(min=Modelica.Constants.small) "Stribeck velocity";
    extends Modelica.Mechanics.Rotational.Interfaces.PartialFriction;
    extends Modelica.Thermal.HeatTransfer.Interfaces.PartialElementaryConditionalHeatPortWithoutT;
    SI.Angle phi "Angle of the flanges relative to the support";
    SI.Torque tau "Friction torque (positive against forward motion)";
    SI.AngularVelocity w "Angular velocity of the flanges";
    SI.AngularAcceleration a "Angular acceleration of the flanges";
  protected
    Real s "Direction of the sliding law: 1 forward, -1 backward";
  equation
    // The sliding friction at w = 0 is the break-away torque: the decay starts there.
    tau0 = peak*tau_c;
    tau0_max = peak*tau_c;
    free = false;
    phi = flange_a.phi - phi_support;
    flange_b.phi = flange_a.phi;
    w = der(phi);
    a = der(w);
    w_relfric = w;
    a_relfric = a;
    flange_a.tau + flange_b.tau - tau = 0;
    s = if startForward then 1 elseif startBackward then -1
        elseif pre(mode) == Forward then 1 else -1;
    tau = if locked then sa*unitTorque
          else s*(tau_c + (peak - 1)*tau_c*exp(-s*w/w_stribeck)) + d*w;
    lossPower = tau*w_relfric;
  end StribeckBearingFriction;

  parameter SI.Mass m = 1.0 "Link mass";
  parameter SI.Length l = 1.0 "Link length (geometry only)";
  parameter SI.Length lc = 1.0 "Joint axis to centre of mass";
  parameter SI.MomentOfInertia Jc = 0.0 "Inertia about the centre of mass";
  parameter SI.Acceleration g = 0.0 "Gravity along -y (0: horizontal link, as in the paper)";
  parameter SI.Torque tau_c(min=0) = 5.0 "Coulomb friction torque (paper tau_slip)";
  parameter SI.RotationalDampingConstant d(min=0) = 0.0 "Viscous friction";
  parameter Real peak(min=1) = 1.0 "Break-away / Coulomb torque ratio";
  parameter SI.AngularVelocity w_stribeck(min=0) = 0.0
    "Stribeck velocity, 0 = no Stribeck decay";
  parameter SI.Angle q_start = 0.0 "Initial angle";
  parameter SI.AngularVelocity qd_start = 0.0 "Initial velocity";
  parameter SI.Time h_max = 1e-4 "Largest inner integration step (C model only)";

  Modelica.Blocks.Interfaces.RealInput tau(unit="N.m") "Joint torque applied by the actuator";
  Modelica.Blocks.Interfaces.RealOutput q(unit="rad", displayUnit="deg") "Joint angle";
  Modelica.Blocks.Interfaces.RealOutput qd(unit="rad/s", displayUnit="deg/s")
    "Joint velocity";
  Modelica.Blocks.Interfaces.RealOutput qdd(unit="rad/s2") "Joint acceleration";
  Modelica.Blocks.Interfaces.RealOutput tau_f(unit="N.m") "Friction torque against motion";
  Modelica.Blocks.Interfaces.IntegerOutput mode "-1 backward, 0 stuck, 1 forward";
  Modelica.Blocks.Interfaces.RealOutput J(unit="kg.m2")
    "Inertia about the joint J = Jc + m lc^2: the 1x1 joint-space mass matrix";

  Modelica.Mechanics.Rotational.Sources.Torque actuator;
  Modelica.Mechanics.Rotational.Sources.Torque gravity "Gravity torque -m g lc cos(q)";
  Modelica.Mechanics.Rotational.Components.Inertia link(
    J=Jc + m*lc^2,
    phi(start=q_start, fixed=true),
    w(start=qd_start, fixed=true));
  Modelica.Mechanics.Rotational.Sensors.TorqueSensor frictionTorque;
  Modelica.Mechanics.Rotational.Components.BearingFriction coulomb(
    tau_pos=[0, tau_c; 1, tau_c + d],
    peak=peak) if w_stribeck <= 0;
  StribeckBearingFriction stribeck(
    tau_c=tau_c,
    d=d,
    peak=peak,
    w_stribeck=w_stribeck) if w_stribeck > 0;
equation
  connect(tau, actuator.tau);
  connect(actuator.flange, link.flange_a);
  connect(gravity.flange, link.flange_a);
  gravity.tau = -m*g*lc*cos(link.phi);
  connect(link.flange_b, frictionTorque.flange_a);
  connect(frictionTorque.flange_b, coulomb.flange_a);
  connect(frictionTorque.flange_b, stribeck.flange_a);
  q = link.phi;
  qd = link.w;
  qdd = link.a;
  tau_f = frictionTorque.tau;
  mode = if qd > 0 then 1 elseif qd < 0 then -1 else 0;
  J = link.J;
  annotation (experiment(StopTime=2, Interval=0.001));
end Link1DOF;
