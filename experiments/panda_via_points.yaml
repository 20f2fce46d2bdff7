name: panda_via_points
description: >-
  TDC vs TDCIM on a Franka Emika Panda (7 DOF) generated from its published URDF, with
  gravity and stick/slip friction on every joint; each joint moves through its own via
  points, reversing at its own times; Mbar tuned with 'tdcim-cosim tune';
  TDCIM's maximum error is 0.6-3.3 % of TDC's on the seven joints (TDC 0.070-1.66 deg, TDCIM 0.0011-0.014 deg); Theorem 1 holds for TDCIM, TDC's sufficient condition holds for no diagonal Mbar here
plant:
  # URDF: franka_ros panda_description as shipped by the example-robot-data package
  # (pip install -e '.[robots]'); masses, centres of mass and inertias are the URDF's.
  # The fingers are held closed; the hand is merged into link 7.
  urdf: example-robot-data:panda_description/urdf/panda.urdf
  base: panda_link0
  tip: panda_hand
  locked: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
  # The URDF gives damping 0.003 N.m.s/rad and no friction. A documented choice: Coulomb
  # friction 5 % of each joint's torque limit (the URDF's <limit effort>: 87 N.m for
  # joints 1-4, 12 N.m for joints 5-7), break-away 20 % above Coulomb with a Stribeck
  # velocity of 0.05 rad/s, viscous friction 0.5 N.m.s/rad (joints 1-4) and
  # 0.1 N.m.s/rad (joints 5-7). No rotor inertia: the URDF does not give it.
  joints:
    panda_joint1: {tau_c: 4.35, d: 0.5, peak: 1.2, w_stribeck: 0.05}
    panda_joint2: {tau_c: 4.35, d: 0.5, peak: 1.2, w_stribeck: 0.05}
    panda_joint3: {tau_c: 4.35, d: 0.5, peak: 1.2, w_stribeck: 0.05}
    panda_joint4: {tau_c: 4.35, d: 0.5, peak: 1.2, w_stribeck: 0.05}
    panda_joint5: {tau_c: 0.6, d: 0.1, peak: 1.2, w_stribeck: 0.05}
    panda_joint6: {tau_c: 0.6, d: 0.1, peak: 1.2, w_stribeck: 0.05}
    panda_joint7: {tau_c: 0.6, d: 0.1, peak: 1.2, w_stribeck: 0.05}
# Mbar [kg.m2] from 'tdcim-cosim tune experiments/panda_via_points.yaml --no-refine
# --max-chattering 3' (a shared scale on each joint's mean inertia M_ii along the
# reference, then each joint in turn; chattering bound raised from 2 to 3 as for the UR5).
# TDCIM: the tuned Mbar (Theorem 1 holds along the reference). TDC: its sufficient
# condition ||I - M^-1 Mbar|| < 1 holds for no diagonal Mbar on this arm (the inertial
# coupling of joints 1 and 3 makes I - M^-1 Mbar expand for every scale), so tune finds no
# admissible point; the Mbar below is the best bounded, non-chattering point of the same
# search (shared scale s = 0.229), with that condition not holding.
controllers:
  - label: TDC
    class: tdc
    params: {Mbar: [0.1387, 0.3813, 0.2471, 0.2218, 0.0094, 0.0124, 0.0015], KD: 20.0,
             KP: 100.0}
  - label: TDCIM
    class: tdcim
    params: {Mbar: [0.08995, 0.3813, 0.1602, 0.2218, 0.02246, 0.01244, 0.005621], KD: 20.0,
             KP: 100.0}
trajectory:
  type: via_points
  # per joint: via-point times [s] and angles [rad] inside the URDF's limits, around the
  # Panda's usual ready pose [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
  joints:
    - {t: [0.0, 1.1, 2.3, 3.5, 4.0], q: [0.0, 0.4, -0.2, 0.2, 0.2]}
    - {t: [0.0, 1.5, 2.9, 4.0], q: [-0.785, -0.5, -0.9, -0.7]}
    - {t: [0.0, 0.9, 2.1, 3.3, 4.0], q: [0.0, 0.3, -0.2, 0.2, 0.1]}
    - {t: [0.0, 1.3, 2.7, 4.0], q: [-2.356, -2.0, -2.5, -2.3]}
    - {t: [0.0, 0.8, 1.8, 3.0, 4.0], q: [0.0, 0.4, -0.3, 0.3, 0.0]}
    - {t: [0.0, 1.6, 3.1, 4.0], q: [1.571, 1.9, 1.4, 1.6]}
    - {t: [0.0, 1.0, 2.5, 4.0], q: [0.785, 1.2, 0.5, 0.8]}
step: 0.001
duration: 4.0
outputs:
  plots: [error, torque, joints, friction]
