"""``report.md``: the experiment's setup, a metrics table and the figures, in Markdown."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from tdcim_cosim.experiment.joints import effort_units, shown
from tdcim_cosim.experiment.metrics import METRICS, joint_units
from tdcim_cosim.experiment.runner import ExperimentResult, RunResult
from tdcim_cosim.experiment.schema import parameters_text

PLOT_CAPTIONS = {
    "error": "Tracking error e = q_d - q [deg]; dotted lines: reference velocity crosses zero",
    "torque": "Joint torque tau applied to the plant [N.m]",
    "friction": "Friction torque tau_f in the plant [N.m]",
    "tracking": "Desired and measured joint angle [deg]",
    "joints": "Tracking error [deg] and torque [N.m] per joint (as the paper's Fig. 12)",
    "xy": "End-effector path against the reference, deviation magnified (as Fig. 13)",
}


def render_report(result: ExperimentResult, *, plots: Sequence[Path] = (),
                  csv_files: Sequence[str] = ()) -> str:
    """The report as Markdown text; ``plots`` are embedded by file name."""
    e = result.experiment
    lines = [f"# {e.name}", ""]
    if e.description:
        lines += [e.description.strip(), ""]
    lines += _setup(result) + [""] + _metrics_table(result) + [""]
    lines += _comparison_table(result) + _reversals(result)
    failures = [r for r in result.runs if r.failure is not None]
    if failures:
        lines += ["**Runs that stopped early** (data recorded up to the stop is kept):", ""]
        lines += [f"- {r.label}: {r.status} at t = {r.failure.time:.6g} s: {r.failure.cause}"
                  for r in failures] + [""]
    noted = [r for r in result.runs if r.notes]
    if noted:
        lines += ["**Notes**:", ""]
        lines += [f"- {r.label}: {note}" for r in noted for note in r.notes] + [""]
    for path in plots:
        caption = PLOT_CAPTIONS.get(path.stem, path.stem)
        lines += [f"## {caption}", "", f"![{caption}]({path.name})", ""]
    if csv_files:
        lines += ["## Data", "", "Time series per run (CSV, one row per communication "
                  "point): " + ", ".join(f"[{f}]({f})" for f in csv_files) + "; "
                  "metrics: [summary.json](summary.json).", ""]
    return "\n".join(lines)


def _setup(result: ExperimentResult) -> list[str]:
    e = result.experiment
    params = parameters_text(e.plant.parameters) or "defaults"
    traj = ", ".join(f"{k} = {v}" for k, v in e.trajectory.params.items()) or "defaults"
    lines = [
        "## Setup", "",
        f"- plant: {e.plant.label}"
        f"{f' (FMI {e.plant.version})' if e.plant.builtin else ''}; parameters: {params}; "
        f"initial state: {_initial_state(result)}",
        f"- reference: {e.trajectory.type} ({traj})",
        f"- communication step L = {e.step * 1e3:g} ms, t0 = {e.start_time:g} s, "
        f"duration {e.duration:g} s ({e.n_steps} steps)",
        "- controllers:",
    ]
    if e.components:
        algorithm = {"gauss_seidel": "Gauss-Seidel (a slave stepped after those that feed "
                     "it, its input the upstream output at t_k+1)",
                     "jacobi": "Jacobi (outputs at t_k: one step of coupling delay)"}
        names = ", ".join(f"{c.name} ({c.builtin or c.fmu.name})" for c in e.components)
        lines.insert(-1, f"- components: {names}; FMU -> FMU connections: "
                     f"{algorithm[e.algorithm]}")
        delayed = sorted({c for r in result.runs for c in r.delayed})
        if delayed:
            lines.insert(-1, f"- loop of FMU -> FMU connections broken at "
                         f"{', '.join(f'`{c}`' for c in delayed)}: this connection is fed "
                         "the value at t_k (one communication step of delay)")
        iterated = sorted({c for r in result.runs for c in r.iterated})
        if iterated:
            per_step = max(r.iterations for r in result.runs)
            lines.insert(-1, f"- loop of FMU -> FMU connections broken at "
                         f"{', '.join(f'`{c}`' for c in iterated)} and iterated to convergence at "
                         f"every step (FMU states set back; {per_step:.2f} iterations per "
                         "step on average): no delay")
    for c in e.controllers:
        p = ", ".join(f"{k} = {v}" for k, v in c.params.items()) or "defaults"
        lines.append(f"  - {c.label}: `{c.kind}` ({p})")
    return lines + _execution(result)


def _execution(result: ExperimentResult) -> list[str]:
    """Which loop ran each run (native or Python) and why, runs of the same grouped."""
    groups: dict[tuple[str, str], list[str]] = {}
    for run in result.runs:
        groups.setdefault((run.executor, run.executor_reason), []).append(run.label)
    return [f"- execution: {executor} loop for {', '.join(labels)} ({reason})"
            for (executor, reason), labels in groups.items()]


def _initial_state(result: ExperimentResult) -> str:
    """``from reference``, or what went wrong with it (see the notes)."""
    text = result.experiment.plant.initial_state.replace("_", " ")
    if any(r.notes for r in result.runs):
        text += " **not reached** (the plant started elsewhere: see the notes)"
    return text


def _metrics_table(result: ExperimentResult) -> list[str]:
    n = result.experiment.plant.n
    joints = [""] if n == 1 else [f" j{j + 1}" for j in range(n)]
    errors, efforts = _units(result)
    header = ["run", "controller", "status"]
    types = result.experiment.plant.joint_kinds
    for m in METRICS.values():
        header += [f"{m.label} [{u}]{j}" for j, u in zip(joints, joint_units(m.name, types),
                                                         strict=True)]
    lines = ["## Results", "", "| " + " | ".join(header) + " |",
             "|" + "---|" * len(header)]
    for run in result.runs:
        lines.append("| " + " | ".join(_row(run)) + " |")
    return lines


def _row(run: RunResult) -> list[str]:
    m = run.metrics
    cells = [run.label, f"`{run.controller}`", run.status]
    for name, metric in METRICS.items():
        cells += [format(v, metric.fmt) for v in getattr(m, name)]
    return cells


def _units(result: ExperimentResult) -> tuple[list[str], list[str]]:
    """Per joint: the unit of errors (deg, or mm for a prismatic joint) and of torques
    (N.m, or N)."""
    types = result.experiment.plant.joint_kinds
    return shown(types)[0], effort_units(types)


def _comparison_table(result: ExperimentResult) -> list[str]:
    """The paper's Table IV: maximum error per joint of each run, and each run's error as a
    percentage of the first run's."""
    runs = result.runs
    if len(runs) < 2:
        return []
    first = runs[0]
    errors = _units(result)[0]
    same = errors[0] if len(set(errors)) == 1 else "deg or mm"
    header = ["joint"] + [f"{r.label} max \\|e\\| [{same}]" for r in runs]
    header += [f"{r.label} / {first.label} [%]" for r in runs[1:]]
    lines = ["## Maximum tracking errors (as the paper's Table IV)", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for j in range(result.experiment.plant.n):
        cells = [f"{j + 1}"] + [f"{r.metrics.max_abs_error_deg[j]:.4g}" for r in runs]
        ref = first.metrics.max_abs_error_deg[j]
        cells += [f"{100 * r.metrics.max_abs_error_deg[j] / ref:.1f}" if ref > 0 else "-"
                  for r in runs[1:]]
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def _reversals(result: ExperimentResult) -> list[str]:
    """The instants where the reference velocity of a joint crosses zero."""
    if not result.events:
        return []
    n = result.experiment.plant.n
    lines = ["Reference velocity crosses zero (where Coulomb friction reverses) at:", ""]
    for j in range(n):
        times = ", ".join(f"{t:.3f} s" for t, i in result.events if i == j)
        lines.append(f"- joint {j + 1}: {times or 'never'}")
    return lines + [""]
