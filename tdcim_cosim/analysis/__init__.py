"""Analysis on top of runs: Theorem 1 and the TDC condition along the reference, M(q) from a
plant FMU, kinematics of the 2-DOF arm, and the tuning of Mbar."""
