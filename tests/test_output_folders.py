"""Output folders: ``--force`` replaces only what tdcim-cosim wrote, one writer per folder,
leftovers of killed commands cleaned up, write failures keep the computed runs.

The commands run as subprocesses (``tdcim-cosim ...``) on a 50 ms experiment."""

from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest
import yaml
from cli_helpers import cli

from tdcim_cosim.errors import UserError
from tdcim_cosim.interrupts import deferred_interrupt
from tdcim_cosim.outputs.folders import (
    MARKER,
    OutdirLock,
    check_outdir,
    check_replaceable,
    protected_reason,
)
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep.store import claim_outdir


def short_experiment(folder: Path, name: str = "short", **changes) -> Path:
    """The paper experiment shortened to 50 ms, without plots, written to ``folder``."""
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update({"name": name, "duration": 0.05, "outputs": {"plots": [], "report": False},
                 **changes})
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def one_line(stderr: str) -> str:
    assert stderr.strip().count("\n") == 0, stderr
    return stderr.strip()


def test_force_refuses_a_folder_not_written_by_us_and_leaves_it_untouched(tmp_path):
    experiment = short_experiment(tmp_path)
    thesis = tmp_path / "thesis"
    thesis.mkdir()
    (thesis / "chapter1.tex").write_text("years of work")
    proc = cli("run", experiment, "-o", thesis, "--force")
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert f"will not replace {str(thesis)!r}" in line and f"no {MARKER} marker" in line
    assert [p.name for p in thesis.iterdir()] == ["chapter1.tex"]
    assert (thesis / "chapter1.tex").read_text() == "years of work"


@pytest.mark.parametrize("where, reason", [
    (".", "the working folder"),
    ("exp", "holds short.yaml, the experiment file"),
    ("home", "the home folder"),
], ids=["cwd", "experiment-folder", "home"])
def test_force_refuses_protected_folders(tmp_path, where, reason):
    experiment = short_experiment(tmp_path / "exp")
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / MARKER).write_text("{}")  # even with a marker
    env = {**os.environ, "HOME": str(tmp_path / "home")}
    proc = cli("run", experiment, "-o", where, "--force", cwd=tmp_path, env=env)
    assert proc.returncode == 2
    assert reason in one_line(proc.stderr)
    assert experiment.is_file() and (tmp_path / "home" / MARKER).is_file()


def test_without_force_what_force_would_refuse_says_why_at_once(tmp_path, monkeypatch):
    """A path that ``--force`` would not replace either is refused with that reason, not
    with a hint to use ``--force``; a folder we wrote gets the hint."""
    experiment = short_experiment(tmp_path / "exp")
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    proc = cli("run", experiment, "-o", notes)
    assert proc.returncode == 2
    assert one_line(proc.stderr) == (f"tdcim-cosim run: error: will not replace "
                                     f"{str(notes)!r}: it is not a folder; choose a folder "
                                     "with -o")
    assert notes.read_text() == "mine"
    thesis = tmp_path / "thesis"
    thesis.mkdir()
    (thesis / "chapter1.tex").write_text("years of work")
    ours = tmp_path / "ours"
    ours.mkdir()
    (ours / MARKER).write_text("{}")
    monkeypatch.chdir(tmp_path)
    expected = {thesis: f"no {MARKER} marker", Path("."): "the working folder",
                ours: "already exists; use --force"}
    for folder, reason in expected.items():
        with pytest.raises(UserError) as caught:
            check_outdir(folder)
        assert reason in str(caught.value)
        assert ("--force" in str(caught.value)) == (folder == ours)


def test_filesystem_root_is_protected():
    assert protected_reason(Path("/")) is not None
    with pytest.raises(UserError, match="will not replace '/'"):
        check_replaceable(Path("/"))


def test_force_replaces_a_folder_we_wrote(tmp_path):
    experiment = short_experiment(tmp_path)
    out = tmp_path / "out"
    assert cli("run", experiment, "-o", out, "--quiet").returncode == 0
    marker = json.loads((out / MARKER).read_text())
    assert marker["written_by"] == "tdcim-cosim" and marker["kind"] == "run"
    (out / "summary.json").write_text("{}")  # changed, to see that it is replaced
    proc = cli("run", experiment, "-o", out, "--force", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text())["runs"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "short.yaml"]  # no lock left


def test_force_replaces_a_results_folder_of_an_earlier_version(tmp_path):
    experiment = short_experiment(tmp_path)
    out = tmp_path / "out"
    assert cli("run", experiment, "-o", out, "--quiet").returncode == 0
    (out / MARKER).unlink()  # as an earlier version wrote it
    assert cli("run", experiment, "-o", out, "--force", "--quiet").returncode == 0
    (out / MARKER).unlink()
    (out / "notes.txt").write_text("mine")  # a file we never write: no longer ours
    proc = cli("run", experiment, "-o", out, "--force", "--quiet")
    assert proc.returncode == 2 and "not written by tdcim-cosim" in proc.stderr
    assert (out / "notes.txt").read_text() == "mine"


def test_sweep_and_tune_force_only_empty_their_own_folders(tmp_path):
    identity = {"id": "abc"}
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "data.csv").write_text("1,2\n")
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    for kind in ("sweep", "tune"):
        for force in (True, False):  # without --force too: it would not help
            with pytest.raises(UserError, match="not written by tdcim-cosim"):
                claim_outdir(mine, identity, force=force, kind=kind)
            with pytest.raises(UserError, match="it is not a folder; choose a folder"):
                claim_outdir(notes, identity, force=force, kind=kind)
        assert (mine / "data.csv").is_file() and notes.read_text() == "mine"
    sweep = tmp_path / "sweep"
    assert claim_outdir(sweep, identity) is False
    (sweep / "points").mkdir()
    assert claim_outdir(sweep, identity) is True  # the same sweep resumes
    with pytest.raises(UserError, match="holds another sweep; use --force"):
        claim_outdir(sweep, {"id": "other"})
    assert claim_outdir(sweep, {"id": "other"}, force=True) is False  # ours: emptied
    assert sorted(p.name for p in sweep.iterdir()) == [MARKER, "sweep.json"]
    experiment = short_experiment(tmp_path / "exp")
    with pytest.raises(UserError, match="holds short.yaml"):
        claim_outdir(tmp_path / "exp", identity, keep=(experiment,))


def test_sweep_cli_refuses_an_unmarked_folder(tmp_path):
    experiment = short_experiment(tmp_path, sweep={"grid": {"controllers[*].params.Mbar":
                                                            [0.5, 1.0]}})
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("x")
    proc = cli("sweep", experiment, "-o", mine, "--force", "--quiet", "--workers", "1")
    assert proc.returncode == 2
    assert "not written by tdcim-cosim" in one_line(proc.stderr)
    assert [p.name for p in mine.iterdir()] == ["keep.txt"]


def test_a_second_command_writing_the_same_folder_is_refused(tmp_path):
    experiment = short_experiment(tmp_path)
    out = tmp_path / "out"
    with OutdirLock(out, "run"):  # another command is writing out
        proc = cli("run", experiment, "-o", out)
        assert proc.returncode == 2
        line = one_line(proc.stderr)
        assert "is being written by another tdcim-cosim command" in line
        assert f"run, pid {os.getpid()}" in line
        assert not out.exists()
    assert cli("run", experiment, "-o", out, "--quiet").returncode == 0  # free again


def test_leftovers_of_a_killed_write_are_removed(tmp_path):
    experiment = short_experiment(tmp_path)
    for name in (".out.partial-x1y2", ".out.old-1234", ".other.partial-1"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text("{}")
    assert cli("run", experiment, "-o", tmp_path / "out", "--quiet").returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.partial-1", "out",
                                                          "short.yaml"]


def test_an_unwritable_place_is_refused_before_simulating(tmp_path):
    experiment = short_experiment(tmp_path)
    (tmp_path / "file").write_text("not a folder")
    proc = cli("run", experiment, "-o", tmp_path / "file" / "out")
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert "cannot write results folder" in line and str(tmp_path / "file") in line
    assert "TDC" not in proc.stdout  # no run was made


@pytest.fixture
def small_disk(tmp_path):
    """A 256 kB tmpfs (needs root with the right to mount, as on the CI machine)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mount = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)],
                           capture_output=True, text=True)
    if mount.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {mount.stderr.strip()}")
    yield disk
    subprocess.run(["umount", str(disk)], check=True)


def test_a_full_disk_keeps_the_runs_in_the_temporary_directory(tmp_path, small_disk):
    experiment = short_experiment(tmp_path, duration=2.0)  # CSVs of ~400 kB: do not fit
    rescue_root = tmp_path / "tmp"
    rescue_root.mkdir()
    env = {**os.environ, "TMPDIR": str(rescue_root)}
    proc = cli("run", experiment, "-o", small_disk / "out", env=env)
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert "cannot write results folder" in line and "No space left on device" in line
    [rescue] = [p for p in rescue_root.iterdir() if p.name.startswith("tdcim-cosim-out-")]
    assert f"written to {rescue} instead" in line
    assert sorted(p.name for p in rescue.iterdir()) == [MARKER, "TDC.csv", "TDCIM.csv",
                                                        "summary.json"]
    assert len((rescue / "TDC.csv").read_text().splitlines()) == 1 + 2001
    assert list(small_disk.iterdir()) == []  # no partial folder left on the full disk


def test_an_interrupt_while_writing_is_held_back_until_the_write_is_done():
    done = []
    with pytest.raises(KeyboardInterrupt), deferred_interrupt():
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGTERM)
        done.append("written")
    assert done == ["written"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_temporary_folders_of_killed_processes_are_removed(tmp_path):
    """FMU extractions and run recordings of a process that was killed (its pid no longer
    runs) are removed by the next command; those of running processes are kept."""
    experiment = short_experiment(tmp_path)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = [tmp / f"tdcim-tmp-fmu-{dead.pid}-abc", tmp / f"tdcim-tmp-run-{dead.pid}-def"]
    alive = tmp / f"tdcim-tmp-fmu-{os.getpid()}-ghi"
    for folder in (*stale, alive):
        folder.mkdir()
        (folder / "data").write_text("x")
    proc = cli("run", experiment, "-o", tmp_path / "out", "-q",
               env={**os.environ, "TMPDIR": str(tmp)})
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp.iterdir()) == [alive.name]


def test_ctrl_c_while_the_data_is_written_keeps_the_folder(tmp_path, monkeypatch):
    """A Ctrl-C that arrives while the CSVs are written is held back until the data is
    written, and then the results folder is put in place (without plots) before it is
    raised: nothing computed is lost."""
    from tdcim_cosim.experiment.runner import run_experiment
    from tdcim_cosim.experiment.schema import load_experiment
    from tdcim_cosim.outputs import results

    result = run_experiment(load_experiment(short_experiment(tmp_path)))
    write_csv = results.write_csv

    def interrupted_write(run, path):  # the user's Ctrl-C, in the middle of the data
        os.kill(os.getpid(), signal.SIGINT)
        return write_csv(run, path)

    monkeypatch.setattr(results, "write_csv", interrupted_write)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        results.write_results(result, out)
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "TDC.csv", "TDCIM.csv",
                                                     "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert [r["status"] for r in summary["runs"]] == ["ok", "ok"]
    assert not list(tmp_path.glob(".out.partial-*"))
