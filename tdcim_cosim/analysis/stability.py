"""The paper's sufficient stability conditions, evaluated for a mass matrix M(q).

TDCIM, Theorem 1: with Omega = I - sqrt(Mbar) M^-1 sqrt(Mbar) = P Lambda P^-1 and, per
eigenvalue lambda_i, a_i = lambda_i + sqrt(lambda_i^2 - lambda_i), b_i = lambda_i -
sqrt(lambda_i^2 - lambda_i) (complex for 0 < lambda_i < 1), the controlled arm is L_inf
stable if ||A'|| < 1 and ||B'|| < 1 along the motion, A' = P A P^-1, B' = P B P^-1.
Omega is symmetric (M symmetric, Mbar diagonal), so P is orthogonal and the induced
2-norms are max |a_i| and max |b_i|. In the scalar case this is 0 < Mbar < 4/3 M.

TDC: the classical condition ||I - M^-1 Mbar|| < 1, in the scalar case 0 < Mbar < 2 M.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Theorem1Point:
    """The condition at one configuration.

    Attributes
    ----------
    lambdas : ndarray, shape (n,)
        eigenvalues of Omega [1]
    norm_A, norm_B : float
        ||A'||_i2 and ||B'||_i2 [1]
    norm_tdc : float
        ||I - M^-1 Mbar||_i2, the TDC condition [1]
    """

    lambdas: NDArray[np.float64]
    norm_A: float
    norm_B: float
    norm_tdc: float

    @property
    def tdcim_holds(self) -> bool:
        return self.norm_A < 1.0 and self.norm_B < 1.0

    @property
    def tdc_holds(self) -> bool:
        return self.norm_tdc < 1.0

    @property
    def tdcim_margin(self) -> float:
        """1 - max(||A'||, ||B'||): positive when Theorem 1 holds."""
        return 1.0 - max(self.norm_A, self.norm_B)


def theorem1(M: NDArray[np.float64], Mbar: NDArray[np.float64]) -> Theorem1Point:
    """Evaluate Theorem 1 (and the TDC condition) for mass matrix M [kg.m2], shape (n, n),
    and the diagonal of Mbar [kg.m2], shape (n,)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    return _theorem1_points(M[None], Mbar)[0]


def _theorem1_points(masses: NDArray[np.float64], Mbar: NDArray[np.float64]
                     ) -> list[Theorem1Point]:
    """:func:`theorem1` at each of ``masses``, shape (K, n, n), in one pass of stacked
    linear algebra (the same routine on each matrix: the same numbers)."""
    mbar = np.atleast_1d(np.asarray(Mbar, dtype=float))
    if np.any(mbar <= 0):
        raise ValueError(f"Mbar: expected positive diagonal entries, got {mbar}")
    s = np.sqrt(mbar)
    eye = np.eye(len(mbar))
    Minv = np.linalg.inv(masses)
    Omega = eye - s[None, :, None] * Minv * s[None, None, :]
    lambdas = np.linalg.eigvalsh(0.5 * (Omega + np.swapaxes(Omega, 1, 2)))
    root = np.sqrt(lambdas.astype(complex) ** 2 - lambdas)
    norm_a = np.max(np.abs(lambdas + root), axis=1)
    norm_b = np.max(np.abs(lambdas - root), axis=1)
    norm_tdc = np.linalg.norm(eye - Minv * mbar[None, None, :], 2, axis=(1, 2))
    return [Theorem1Point(lam, float(a), float(b), float(t))
            for lam, a, b, t in zip(lambdas, norm_a, norm_b, norm_tdc, strict=True)]


@dataclass(frozen=True)
class Theorem1Report:
    """Theorem 1 along a trajectory: the worst point and whether it holds everywhere."""

    times: NDArray[np.float64]
    points: list[Theorem1Point]

    @property
    def worst_index(self) -> int:
        return int(np.argmin([p.tdcim_margin for p in self.points]))

    @property
    def worst(self) -> Theorem1Point:
        return self.points[self.worst_index]

    @property
    def t_worst(self) -> float:
        return float(self.times[self.worst_index])

    @property
    def tdcim_holds(self) -> bool:
        return all(p.tdcim_holds for p in self.points)

    @property
    def tdc_holds(self) -> bool:
        return all(p.tdc_holds for p in self.points)


def along(times: NDArray[np.float64], masses: NDArray[np.float64],
          Mbar: NDArray[np.float64]) -> Theorem1Report:
    """Theorem 1 at each of the mass matrices ``masses`` [kg.m2], shape (K, n, n), taken at
    ``times`` [s], shape (K,)."""
    masses = np.asarray(masses, dtype=float).reshape(len(times), *np.shape(masses)[-2:])
    return Theorem1Report(np.asarray(times, dtype=float), _theorem1_points(masses, Mbar))
