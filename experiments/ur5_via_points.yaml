name: ur5_via_points
description: >-
  TDC vs TDCIM on a Universal Robots UR5 (6 DOF) generated from its published URDF, with
  gravity and stick/slip friction on every joint; each joint moves through its own via
  points, reversing at its own times; Mbar tuned with 'tdcim-cosim tune';
  TDCIM's maximum error is 2.3-19.6 % of TDC's on the six joints (TDC 0.021-0.28 deg, TDCIM 0.0016-0.010 deg), both sufficient stability conditions hold along the reference
plant:
  # URDF: ros-industrial ur_description as shipped by the example-robot-data package
  # (pip install -e '.[robots]'); masses, centres of mass and inertias are the URDF's.
  urdf: example-robot-data:ur_description/urdf/ur5_robot.urdf
  base: base_link
  tip: tool0
  # The URDF gives no friction (<dynamics damping="0" friction="0">). A documented
  # choice: Coulomb friction 5 % of each joint's torque limit (the URDF's <limit effort>:
  # 150 N.m for joints 1-3, 28 N.m for the wrist), break-away 20 % above Coulomb with a
  # Stribeck velocity of 0.05 rad/s, viscous friction 1 N.m.s/rad (joints 1-3) and
  # 0.2 N.m.s/rad (wrist). No rotor inertia: the URDF does not give it.
  joints:
    shoulder_pan_joint: {tau_c: 7.5, d: 1.0, peak: 1.2, w_stribeck: 0.05}
    shoulder_lift_joint: {tau_c: 7.5, d: 1.0, peak: 1.2, w_stribeck: 0.05}
    elbow_joint: {tau_c: 7.5, d: 1.0, peak: 1.2, w_stribeck: 0.05}
    wrist_1_joint: {tau_c: 1.4, d: 0.2, peak: 1.2, w_stribeck: 0.05}
    wrist_2_joint: {tau_c: 1.4, d: 0.2, peak: 1.2, w_stribeck: 0.05}
    wrist_3_joint: {tau_c: 1.4, d: 0.2, peak: 1.2, w_stribeck: 0.05}
  # gravity: the FMU default g = [0, 0, -9.81] m/s2 along the base's z axis
# Mbar [kg.m2] from 'tdcim-cosim tune experiments/ur5_via_points.yaml --no-refine
# --max-chattering 3' (a shared scale on each joint's mean inertia M_ii along the
# reference, then each joint in turn: 9 x 7 runs per controller). The chattering bound is
# raised from 2 to 3: TDCIM's torque shows short bursts when coupled joints stick and
# break away (index 1.5-2.6 on the admissible points), which the default refuses.
controllers:
  - label: TDC
    class: tdc
    params: {Mbar: [0.6756, 0.6308, 0.3013, 0.2042, 0.3262, 0.02222], KD: 20.0, KP: 100.0}
  - label: TDCIM
    class: tdcim
    params: {Mbar: [1.042, 0.9728, 0.1953, 0.1324, 0.2115, 0.01441], KD: 20.0, KP: 100.0}
trajectory:
  type: via_points
  # per joint: via-point times [s] and angles [rad]; at rest at each via point, so the
  # velocity reverses where the angles turn
  joints:
    - {t: [0.0, 1.0, 2.2, 3.4, 4.0], q: [0.0, 0.4, -0.2, 0.3, 0.3]}
    - {t: [0.0, 1.4, 2.8, 4.0], q: [-1.2, -0.9, -1.3, -1.1]}
    - {t: [0.0, 0.8, 2.0, 3.2, 4.0], q: [1.4, 1.7, 1.2, 1.6, 1.5]}
    - {t: [0.0, 1.2, 2.6, 4.0], q: [-1.6, -1.2, -1.8, -1.5]}
    - {t: [0.0, 0.9, 1.9, 3.0, 4.0], q: [-1.57, -1.2, -1.8, -1.3, -1.5]}
    - {t: [0.0, 1.5, 3.0, 4.0], q: [0.0, 0.6, -0.3, 0.0]}
step: 0.001
duration: 4.0
outputs:
  plots: [error, torque, joints, friction]
