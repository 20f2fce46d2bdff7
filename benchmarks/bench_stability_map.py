"""The shipped stability-map sweep (``experiments/stability_map_1dof.yaml``, 300 points, 600
runs) against its ideal: CPU and wall time per point with 1 and 2 local workers (and a
local Dask cluster with ``--dask``), issue 15.

The ideal is the C-loop limit (``benchmarks/c_loop_limit.c``: the closed loop in C on the
same FMU, with the point's controller, estimator, friction and divergence bounds) of every
run of the sweep, summed (diverged runs stop where the guard stops them; a diverging
plant makes doStep dearer), divided by the workers for the wall time.
Each sweep is timed whole, as ``tdcim-cosim sweep`` runs it without a store: the parent
preparing the points, the workers starting (a fresh pool per sweep, as in a command of
its own: forked from this process, which has the worker's modules imported as the command
has; a local Dask cluster's from a fresh forkserver that imports for them), running and
returning them. CPU time is the parent's plus that of the worker processes (read from
``/proc`` before the pool closes, their start-up included). With ``--dask`` the local
cluster is timed twice: started with the sweep, and already running ("dask started",
its start-up outside the clock), as a cluster that serves many sweeps is.

The machine is shared and its speed moves (by a third within a minute here): ``--repeat``
rounds, each every backend in turn, each sweep just after the ideal measured again. The
times shown are the min of the rounds; the ratios to the ideal are those of each sweep
to the ideal measured just before it (seconds apart, not minutes), the min and median
of the rounds. Also shown: the CPU time of the parent's
:func:`~tdcim_cosim.sweep.engine.plan` alone (the points prepared, keyed and packed),
the serial part of its share; and, each round, the speed-up the machine itself gives the
C loops of the ideal in 2 processes at once (:func:`machine_speedup`), against which
"2 workers / 1 worker" compares: on a VM whose 2 vCPUs slow each other, 1.8x may be more
than the machine can give.

With ``--dask`` also: the CPU a local cluster of 2 workers takes while idle (its scheduler
and nannies in this process, each worker), as the sweep starts it
(:data:`~tdcim_cosim.sweep.backends.LOCAL_CLUSTER`) and with Dask's defaults, the baseline.

Usage: ``python benchmarks/bench_stability_map.py [--points N] [--dask] [--repeat R]
[--only TEXT]``
"""

from __future__ import annotations

import argparse
import logging
import os
import resource
import shutil
import statistics
import time

from bench_closed_loop import c_loop_limit, make_case

from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.processes import reap_process, receive_message, send_message
from tdcim_cosim.sweep import load_sweep
from tdcim_cosim.sweep.backends import LOCAL_CLUSTER, Backend, DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import evaluate, plan
from tdcim_cosim.sweep.points import expand, prepare


def ideal_cpu(base, points) -> tuple[float, int]:
    """(CPU s, steps) of every run of the sweep as a closed loop in C."""
    seconds, steps, first = 0.0, 0, None
    for p in points:
        e = prepare(base, p).experiment
        for i in range(len(e.controllers)):
            case = make_case(e, i, like=first)
            first = first or case
            per_step, q = c_loop_limit(case, diverging=True)
            seconds += per_step * (len(q) - 1)
            steps += len(q) - 1
    shutil.rmtree(first.unzip, ignore_errors=True)
    return seconds, steps


def machine_speedup(evaluations: list[tuple], workers: int = 2) -> float:
    """Wall time of the ideal's C loops (:func:`ideal_cpu`) of the ``evaluations`` (each
    (base experiment, its points)) in one process over that in ``workers`` processes at
    once, each an equal share of every evaluation's points: the speed-up this machine
    gives the closed loop in C itself on ``workers`` CPUs, the most that as many sweep
    workers can get (the 2 vCPUs of a VM may give less than 2)."""
    one = _ideal_walls([evaluations])
    shares = [[(base, points[i::workers]) for base, points in evaluations]
              for i in range(workers)]
    return max(one) / max(_ideal_walls(shares))


def _ideal_walls(shares: list[list[tuple]]) -> list[float]:
    """Wall seconds of :func:`ideal_cpu` of each share's evaluations, each share in a
    process of its own forked from this one, all at once."""
    children = []
    for share in shares:
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: its wall time on the pipe, then gone
            os.close(read)
            start = time.perf_counter()
            for base, points in share:
                ideal_cpu(base, points)
            send_message(write, time.perf_counter() - start)
            os._exit(0)
        os.close(write)
        children.append((pid, read))
    walls = [receive_message(read) for _, read in children]
    for pid, read in children:
        os.close(read)
        reap_process(pid)
    if None in walls:
        raise RuntimeError("a C-loop process of the machine's speed-up failed")
    return walls


def _min_median(values: list[float]) -> str:
    """``min (median)`` of ``values``, two decimals."""
    return f"{min(values):.2f} ({statistics.median(values):.2f})"


def _cpu() -> float:
    """CPU seconds of this process."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def _process_cpu(pid: int, *, children: bool = True) -> float:
    """CPU seconds (user + system) of process ``pid`` so far, with those of its children
    (the isolation child that runs the runs of a worker's points): living ones read from
    ``/proc``, ended and waited-for ones from the process's own counters of them."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        kids = []
        for task in os.listdir(f"/proc/{pid}/task") if children else ():
            with open(f"/proc/{pid}/task/{task}/children") as f:
                kids += [int(c) for c in f.read().split()]
    except FileNotFoundError:  # ended meanwhile
        return 0.0
    own = sum(int(x) for x in fields[11:15 if children else 13]) / os.sysconf("SC_CLK_TCK")
    return own + sum(_process_cpu(c) for c in kids)


def _server_cpu() -> float:
    """CPU seconds of the forkserver so far (it imports once for all local workers)."""
    from multiprocessing import forkserver

    pid = forkserver._forkserver._forkserver_pid
    return _process_cpu(pid, children=False) if pid else 0.0  # the workers are its children


def _stop_forkserver() -> None:
    """Stop this process's forkserver (if running): the next pool or local cluster starts
    one, which imports for its workers again."""
    from multiprocessing import forkserver

    forkserver._forkserver._stop()


def _workers_cpu(backend: Backend) -> float:
    """CPU seconds of the backend's worker processes so far (their start included; for
    workers from a forkserver, the server's too: its imports serve them all)."""
    if isinstance(backend, LocalBackend):
        return sum(_process_cpu(pid) for pid in backend._pool._processes) + _server_cpu()
    times = backend._client.run(_tree_cpu)  # this script's function, sent by value
    return sum(times.values()) + _server_cpu()  # a local cluster's are forked from it


def _tree_cpu() -> float:
    """CPU seconds of this process and its children (on a Dask worker: the isolation
    child that runs its points' runs)."""
    return _process_cpu(os.getpid())


def sweep(make_backend, base, points, *, started: bool = False
          ) -> tuple[float, float, float, int, float]:
    """(wall s, CPU s of the parent, of the workers, steps simulated, wall s of closing
    the backend) of one sweep on a fresh backend; ``started``: a Dask cluster started (its
    workers running) before the clock starts, as a cluster that serves many sweeps is.
    The wall time ends when the results are in (as the throughput ``tdcim-cosim sweep``
    reports); closing the backend (stopping a local cluster: a fraction of a second) is
    timed apart."""
    if not started:  # its server starts with it too, as in a command of its own
        _stop_forkserver()
    backend: Backend = make_backend()
    if started:
        backend._connect().wait_for_workers(backend.n_workers)
    before = _workers_cpu(backend) if started else _server_cpu()
    cpu, wall = _cpu(), time.perf_counter()
    try:
        results = evaluate(base, points, backend=backend, progress=False)
        wall = time.perf_counter() - wall
        cpu, workers = _cpu() - cpu, _workers_cpu(backend) - before
    finally:
        close = time.perf_counter()
        backend.close()
        close = time.perf_counter() - close
    errors = [r.error for r in results if r.status == "error"]
    assert not errors, errors[:3]
    steps = sum(run["points"] - 1 for r in results for run in r.runs)
    return wall, cpu, workers, steps, close


def idle_cpu(settings: dict, seconds: float = 3.0) -> tuple[float, list[float]]:
    """(this process, each worker) CPU in % of a CPU of an idle local cluster of 2
    workers started with the Dask ``settings``."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(settings):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.WARNING)
    with cluster, Client(cluster) as client:
        client.wait_for_workers(2)
        time.sleep(1.0)  # (the workers' start-up settles)
        own, workers = _cpu(), client.run(_tree_cpu)
        time.sleep(seconds)
        own, after = _cpu() - own, client.run(_tree_cpu)
    return own / seconds * 100, [(after[w] - workers[w]) / seconds * 100 for w in workers]


def _print_idle() -> None:
    rows = {"as the sweep starts it": LOCAL_CLUSTER, "Dask's defaults": {}}
    idle = {name: idle_cpu(settings) for name, settings in rows.items()}
    for name, (own, workers) in idle.items():
        print(f"idle local Dask cluster, {name}: {own + sum(workers):.1f} % of a CPU "
              f"(scheduler and nannies {own:.1f} %, workers "
              f"{', '.join(f'{w:.1f}' for w in workers)} %)")
    ours, theirs = (sum(idle[name][1]) + idle[name][0] for name in rows)
    print(f"idle cluster CPU, ours / Dask's defaults: {ours / theirs:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=None, help="first N points only")
    parser.add_argument("--dask", action="store_true", help="also a local Dask cluster")
    parser.add_argument("--repeat", type=int, default=2,
                        help="rounds (every backend in each, each after the ideal)")
    parser.add_argument("--only", metavar="TEXT",
                        help="only the backends whose name has TEXT ('dask started')")
    args = parser.parse_args()
    base, spec = load_sweep(EXPERIMENTS / "stability_map_1dof.yaml")
    points = expand(spec)[:args.points]
    backends = {"local, 1 worker": (1, lambda: LocalBackend(1), False),
                "local, 2 workers": (2, lambda: LocalBackend(2), False)}
    if args.dask:
        for started in (False, True):
            for n in (1, 2):
                name = f"dask{' started' * started}, {n} worker{'s' * (n > 1)}"
                backends[name] = (n, lambda n=n: DaskBackend(n_workers=n), started)
    if args.only:
        backends = {k: v for k, v in backends.items() if args.only in k}
    ideals, plans, rows = [], [], {name: [] for name in backends}
    speedups = []
    for _ in range(args.repeat):
        cpu = _cpu()
        plan(base, points)
        plans.append(_cpu() - cpu)
        speedups.append(machine_speedup([(base, points)]))
        for name, (_, make, started) in backends.items():
            ideal, ideal_steps = ideal_cpu(base, points)  # just before: the same speed
            ideals.append(ideal)
            wall, parent, worker_cpu, steps, close = sweep(make, base, points,
                                                           started=started)
            assert steps == ideal_steps, (steps, ideal_steps)  # the same runs, stopped alike
            rows[name].append((wall, parent, worker_cpu, close, ideal))
    ideal, n = min(ideals), len(points)
    print(f"stability map: {n} points; C-loop limit {ideal:.2f} s CPU for {ideal_steps} "
          f"steps ({ideal / ideal_steps * 1e6:.2f} us/step); min of {len(ideals)} "
          f"(ideal: {', '.join(f'{x:.2f}' for x in ideals)} s)")
    print(f"{'':<24} {'wall [s]':>9} {'CPU [s]':>8} {'wall/pt [ms]':>13} {'CPU/pt [ms]':>12} "
          f"{'CPU/ideal':>14} {'wall/ideal':>14}")
    walls = {}
    for name, (workers, _, _) in backends.items():
        wall = min(r[0] for r in rows[name])
        parent, worker_cpu = min((r[1] + r[2], r[1], r[2]) for r in rows[name])[1:]
        cpu = parent + worker_cpu
        walls[name] = wall
        close = min(r[3] for r in rows[name])
        cpu_ratio = _min_median([(r[1] + r[2]) / r[4] for r in rows[name]])
        wall_ratio = _min_median([r[0] / (r[4] / workers) for r in rows[name]])
        print(f"{name:<24} {wall:9.2f} {cpu:8.2f} {wall / n * 1e3:13.2f} {cpu / n * 1e3:12.2f} "
              f"{cpu_ratio:>14} {wall_ratio:>14}"
              f"   (parent {parent:.2f} s, workers {worker_cpu:.2f} s; close {close:.2f} s)")
    print("(ratios: to the ideal measured just before each sweep; min (median) of "
          f"{args.repeat} rounds)")
    print(f"plan (prepare, key, pack {n} points): {min(plans):.3f} s CPU")
    ratios = []
    for prefix, what in (("local", "local"), ("dask", "dask (cluster started with the "
                                                       "sweep)"),
                         ("dask started", "dask (cluster running)")):
        one, two = f"{prefix}, 1 worker", f"{prefix}, 2 workers"
        if one in walls and two in walls:
            ratios.append(f"{what} {walls[one] / walls[two]:.2f}x")
    print(f"2 workers / 1 worker (wall): {', '.join(ratios)} (target >= 1.8x); "
          "CPU/ideal target <= 1.5")
    print(f"the C loop itself, 2 processes at once / 1 (wall): {max(speedups):.2f}x "
          f"({statistics.median(speedups):.2f}x), max (median) of {len(speedups)} rounds: "
          "the machine's own speed-up, the most 2 workers can get here")
    if args.dask:
        _print_idle()
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
