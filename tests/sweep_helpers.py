"""The base experiment of the sweep tests."""

from __future__ import annotations


def link_experiment(name: str, duration: float) -> dict:
    """Frictionless 1-DOF link, TDC and TDCIM, divergence bounds (no sweep)."""
    return {
        "name": name,
        "plant": {"builtin": "Link1DOF",
                  "parameters": {"m": 1.0, "l": 1.0, "g": 0.0, "tau_c": 0.0}},
        "controllers": [{"label": "TDC", "class": "tdc",
                         "params": {"Mbar": 1.0, "KD": 20.0, "KP": 100.0}},
                        {"label": "TDCIM", "class": "tdcim",
                         "params": {"Mbar": 1.0, "KD": 20.0, "KP": 100.0}}],
        "trajectory": {"type": "paper_ramp", "acceleration": 1.0, "t_cross": 0.5},
        "duration": duration,
        "divergence": {"max_abs_error": 0.5, "max_abs_tau": 1000.0},
    }
