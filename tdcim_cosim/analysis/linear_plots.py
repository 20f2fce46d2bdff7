"""The closed-loop frequency responses of :mod:`tdcim_cosim.analysis.linear` as a figure."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tdcim_cosim.analysis import linear

DPI = 120


def plot_sensitivity(loops: Sequence[tuple[str, linear.Loop]], path: Path, *,
                     title: str = "") -> Path:
    """|S| and |P S| against frequency up to pi / L, one curve per (label, loop).

    |S| = |1 / (1 + C P)| [1] is the sensitivity at the plant input; |P S| is the response
    of the angle to an input torque disturbance (such as friction) [deg/(N.m)].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax_s, ax_ps = fig.subplots(2, 1, sharex=True)
    for label, loop in loops:
        omega = np.geomspace(0.1, 0.999 * np.pi / loop.L, 800)
        s_mag, ps_mag = linear.sensitivity(loop, omega)
        hz = omega / (2 * np.pi)
        name = f"{label} (Mbar/M = {loop.ratio:g}, {loop.acceleration})"
        ax_s.loglog(hz, s_mag, label=name)
        ax_ps.loglog(hz, np.degrees(ps_mag), label=name)
    ax_s.set_ylabel("|S| = |1/(1 + C P)| [1]")
    ax_ps.set_ylabel("|P S|: torque disturbance -> angle [deg/(N.m)]")
    ax_ps.set_xlabel("frequency [Hz] (up to the Nyquist frequency 1/(2 L))")
    for ax in (ax_s, ax_ps):
        ax.grid(True, which="both", alpha=0.3)
    ax_s.legend(fontsize="small")
    ax_s.set_title(title or "closed-loop frequency response, frictionless plant")
    fig.savefig(path, dpi=DPI)
    return path
