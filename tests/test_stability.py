"""Theorem 1 (TDCIM) and the TDC condition, against the scalar limits of NOTES.md."""

import numpy as np
import pytest

from tdcim_cosim.analysis.stability import along, theorem1


@pytest.mark.parametrize(
    ("ratio", "tdcim", "tdc"),
    [(0.1, True, True), (1.0, True, True), (1.3, True, True), (1.34, False, True),
     (1.99, False, True), (2.01, False, False)],
    ids=lambda v: str(v),
)
def test_scalar_limits_are_4_3_for_tdcim_and_2_for_tdc(ratio, tdcim, tdc):
    point = theorem1(np.array([[2.0]]), np.array([2.0 * ratio]))
    assert point.tdcim_holds is tdcim
    assert point.tdc_holds is tdc


def test_complex_roots_have_modulus_sqrt_lambda():
    point = theorem1(np.array([[1.0]]), np.array([0.36]))  # lambda = 0.64
    assert point.norm_A == pytest.approx(0.8, rel=1e-12)
    assert point.norm_B == pytest.approx(0.8, rel=1e-12)


def test_coupled_mass_matrix_uses_eigenvalues_of_omega():
    M = np.array([[2.0, 0.5], [0.5, 1.0]])
    Mbar = np.array([1.0, 0.4])
    s = np.sqrt(Mbar)
    lam = np.linalg.eigvalsh(np.eye(2) - np.outer(s, s) * np.linalg.inv(M))
    point = theorem1(M, Mbar)
    np.testing.assert_allclose(point.lambdas, lam, rtol=1e-12)
    assert point.tdcim_holds


def test_report_finds_the_worst_point():
    masses = np.array([[[1.0]], [[0.7]], [[1.2]]])
    report = along(np.array([0.0, 1.0, 2.0]), masses, np.array([1.0]))
    assert report.t_worst == 1.0  # smallest M: largest Mbar/M
    assert report.tdcim_holds is False  # 1/0.7 = 1.43 > 4/3
