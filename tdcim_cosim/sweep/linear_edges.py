"""The linear edges of a sweep's stability map, computed while its points run and kept in
the sweep folder.

A linear edge is :func:`~tdcim_cosim.analysis.linear_check.linear_edge`: the largest
stable Mbar / M [1] of a controller's linear closed loop. python-control takes seconds to
import, and the edges of a map a second or more to compute. :func:`meanwhile` has them
computed by a helper process on standby (:class:`~tdcim_cosim.outputs.forked.Standby`)
while the points run: in a thread here, the import would hold the GIL that this process
needs to hand out the points and store them. :func:`keep` writes them to
``linear_edges.json`` in the sweep folder, and a sweep resumed or run again there takes
them from that file (:func:`read`): no helper, no import.

An edge depends on the controller's class and parameters (all but its own Mbar, which
the edge is searched over), the master step and M (:func:`edge_key`). The file is read
back only by the same package version, with the same python-control and the same
analysis code (:func:`stamp`).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import json
from collections.abc import Iterator, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tdcim_cosim import __version__
from tdcim_cosim.outputs.forked import Standby
from tdcim_cosim.sweep.store import write_atomic

if TYPE_CHECKING:
    from tdcim_cosim.experiment.schema import Experiment
    from tdcim_cosim.sweep.spec import SweepSpec

FILE = "linear_edges.json"
LINEAR_CHECK = "tdcim_cosim.analysis.linear_check"
_CODE = ("analysis/linear.py", "analysis/linear_check.py")  # in the package: what computes them

EdgeArgs = tuple[str, dict[str, Any], float, float]
"""The arguments of ``linear_edge``: controller class, parameters, step [s], M [kg.m2]."""


def edge_key(kind: str, params: dict[str, Any], step: float, M: float) -> str:
    """What a linear edge depends on, as a JSON text: all but the controller's own Mbar."""
    others = {k: v for k, v in params.items() if k != "Mbar"}
    return json.dumps([kind, others, step, M], sort_keys=True, default=str)


def stamp() -> dict[str, str]:
    """What the edges of a file were computed with: the package version, python-control's
    version and the SHA-256 of the analysis code."""
    try:
        control = metadata.version("control")
    except metadata.PackageNotFoundError:
        control = "not installed"
    package = Path(__file__).resolve().parent.parent
    code = hashlib.sha256(b"".join((package / p).read_bytes() for p in _CODE)).hexdigest()
    return {"version": __version__, "control": control, "code": code}


def read(folder: Path) -> dict[str, float | None]:
    """The edges kept in ``folder`` by :func:`keep` ({} if none, or if the file is
    unreadable or was written with another :func:`stamp`)."""
    try:
        data = json.loads((folder / FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    edges = data.get("edges") if isinstance(data, dict) and data.get("stamp") == stamp() \
        else None
    if not isinstance(edges, dict):
        return {}
    return {k: v for k, v in edges.items() if v is None or isinstance(v, float)}


class Predictor:
    """``predict(kind, params, step, M)`` for :func:`~tdcim_cosim.sweep.stability_map.
    stability_limits`: the edge known before, else sent by the helper, else computed
    here (where an edge the helper could not compute raises its own error)."""

    def __init__(self, known: Mapping[str, float | None], helper: Standby | None) -> None:
        self.edges: dict[str, float | None] = dict(known)
        """Every edge known so far, by :func:`edge_key`."""
        self._helper = helper

    def __call__(self, kind: str, params: dict[str, Any], step: float, M: float
                 ) -> float | None:
        if self._helper is not None:
            helper, self._helper = self._helper, None
            self.edges.update(helper.result())
        key = edge_key(kind, params, step, M)
        if key not in self.edges:
            self.edges[key] = importlib.import_module(LINEAR_CHECK).linear_edge(
                kind, params, step, M)
        return self.edges[key]

    def take_sent(self) -> None:
        """Add the edges the helper has sent already, without waiting for it or computing
        any here (a sweep that is stopping keeps what is known)."""
        if self._helper is not None:
            helper, self._helper = self._helper, None
            self.edges.update(helper.sent_result(default=[]))


@contextlib.contextmanager
def meanwhile(experiment: Experiment, spec: SweepSpec, points: Sequence[dict[str, Any]],
              known: Mapping[str, float | None]) -> Iterator[Predictor | None]:
    """In the block, the stability map's predictor (None without a map). The edges the
    map will ask for (:func:`~tdcim_cosim.sweep.stability_map.predicted_edges`) that are
    not ``known`` are computed by a helper on standby from now on; none is forked when
    all are known."""
    from tdcim_cosim.sweep.stability_map import predicted_edges

    sm = spec.stability_map
    if sm is None:
        yield None
        return
    expected = predicted_edges(experiment, sm.parameter, points, inertia=sm.inertia)
    missing = [args for args in expected if edge_key(*args) not in known]
    with Standby((LINEAR_CHECK,)) if missing else contextlib.nullcontext() as helper:
        if helper is not None:
            helper.send(f"{__name__}:compute", missing)  # made as soon as imported
        yield Predictor(known, helper)


def compute(expected: Sequence[EdgeArgs]) -> list[tuple[str, float | None]]:
    """(key, edge) of each of the ``expected`` arguments whose edge it computes (in the
    helper; one it cannot is computed again, and said, when the map asks for it)."""
    linear_edge = importlib.import_module(LINEAR_CHECK).linear_edge
    out = []
    for args in expected:
        with contextlib.suppress(Exception):
            out.append((edge_key(*args), linear_edge(*args)))
    return out


def keep(folder: Path, predict: Predictor, known: Mapping[str, float | None]) -> None:
    """Write the edges of ``predict`` to ``folder`` when it knows more than ``known``
    (not at all when the file cannot be written: a later run computes them again)."""
    if predict.edges.keys() - known.keys():
        with contextlib.suppress(OSError):
            write_atomic(folder / FILE, json.dumps({"stamp": stamp(), "edges": predict.edges},
                                                   indent=1, sort_keys=True) + "\n")
