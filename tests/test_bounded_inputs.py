"""Bounded inputs: absurd documents and values are refused quickly, in bounded memory, with
one line naming the file and the key; long runs state and bound their memory."""

from __future__ import annotations

import resource
import time
import zipfile

import pytest
import yaml
from cli_helpers import cli

from tdcim_cosim.errors import ExperimentError, FMUError, short_repr
from tdcim_cosim.experiment.runner import check_memory, memory_need, run_experiment
from tdcim_cosim.experiment.schema import MAX_VALUES, experiment_from_dict, load_experiment
from tdcim_cosim.master.archive import extract_archive, open_archive


def write(tmp_path, data, name="exp.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if isinstance(data, dict) else data)
    return path


def alias_bomb(levels: int = 9) -> str:
    """A YAML document whose 'description' expands to 10**levels strings."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    return "\n".join([*lines, f"description: *a{levels - 1}", ""])


def test_an_alias_bomb_is_refused_fast_in_bounded_memory(tmp_path):
    path = write(tmp_path, alias_bomb())
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    with pytest.raises(ExperimentError, match=rf"exp.yaml: refused: its YAML aliases expand "
                                              rf"it to more than {MAX_VALUES} values"):
        load_experiment(path)
    assert time.perf_counter() - start < 2.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000  # kB


def test_a_recursive_alias_is_refused(tmp_path):
    with pytest.raises(ExperimentError, match="refers to a value that contains it"):
        load_experiment(write(tmp_path, "name: &x [a, *x]\n"))


def test_a_few_aliases_are_fine(tmp_path, paper_dict):
    text = yaml.safe_dump(paper_dict) + "anchors: &p {Mbar: 1.0}\n"
    with pytest.raises(ExperimentError, match="unknown key 'anchors'"):  # read, then checked
        load_experiment(write(tmp_path, text))


def test_messages_quote_values_in_bounded_length(tmp_path, paper_dict):
    paper_dict["duration"] = ["x" * 1000] * 1000
    with pytest.raises(ExperimentError) as err:
        load_experiment(write(tmp_path, paper_dict))
    assert len(str(err.value)) < 500 and "duration" in str(err.value)
    assert len(short_repr(list(range(10**6)))) < 300


def test_non_utf8_file_is_one_line(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: x\ndescription: Gr\xfc\xdfe\n".encode("latin-1"))
    with pytest.raises(ExperimentError, match=r"latin1.yaml: not UTF-8 text \(byte 0xfc at "
                                              r"line 2\); save the file as UTF-8"):
        load_experiment(path)


@pytest.mark.parametrize("key, value, match", [
    ("duration", float("inf"), "duration: Input should be a finite number"),
    ("duration", True, "duration: expected a number, got true"),
    ("step", False, "step: expected a number, got false"),
    ("start_time", True, "start_time: expected a number, got true"),
], ids=["inf-duration", "bool-duration", "bool-step", "bool-start"])
def test_infinite_and_boolean_numbers_are_refused(paper_dict, key, value, match):
    paper_dict[key] = value
    with pytest.raises(ExperimentError, match=match):
        experiment_from_dict(paper_dict)


def test_booleans_refused_in_sections_and_trajectories(paper_dict):
    paper_dict["trajectory"]["t_cross"] = True
    with pytest.raises(ExperimentError, match="trajectory.t_cross: expected a number, got true"):
        experiment_from_dict(paper_dict)
    paper_dict["trajectory"]["t_cross"] = 1.0
    paper_dict["divergence"] = {"max_abs_error": True}
    with pytest.raises(ExperimentError, match="divergence.max_abs_error: expected a number"):
        experiment_from_dict(paper_dict)


@pytest.mark.parametrize("index, key, value, match", [
    (0, "Mbar", True, r"controllers\[0\]\.params\.Mbar: expected a number, got true"),
    (1, "Mbar", False, r"controllers\[1\]\.params\.Mbar: expected a number, got false"),
    (0, "KD", [True], r"controllers\[0\]\.params\.KD: expected numbers, got true/false"),
    (0, "filter_time_constant", True, r"params\.filter_time_constant: expected a number"),
], ids=["tdc-Mbar", "tdcim-Mbar-inherited", "list", "float-only"])
def test_booleans_refused_in_controller_params(paper_dict, index, key, value, match):
    paper_dict["controllers"][index]["params"][key] = value
    with pytest.raises(ExperimentError, match=match) as err:
        experiment_from_dict(paper_dict)
    assert "\n" not in str(err.value)


def test_controller_params_still_take_numbers_and_strings(paper_dict):
    paper_dict["controllers"][0]["params"].update(Mbar=1, acceleration="velocity_difference")
    e = experiment_from_dict(paper_dict)
    assert e.controllers[0].params["Mbar"] == 1


RAISING = """
from tdcim_cosim.controllers.base import DiscreteController

class Broken(DiscreteController):
    def __init__(self, *, n):
        super().__init__(n=n)
        raise RuntimeError("license server not found")

    def reset(self):
        pass

    def step(self, sample):
        return None
"""


def test_a_controller_whose_constructor_raises_is_one_line(tmp_path, paper_dict):
    (tmp_path / "brokenctrl.py").write_text(RAISING)
    paper_dict["controllers"] = [{"label": "X", "class": "brokenctrl:Broken"}]
    path = write(tmp_path, paper_dict)
    proc = cli("run", path, cwd=tmp_path, env={"PYTHONPATH": str(tmp_path),
                                               "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == (f"tdcim-cosim run: error: {path}: controllers[0].class: "
                                   "the constructor of 'brokenctrl:Broken' raised "
                                   "RuntimeError: license server not found")


def test_an_impossible_recording_is_refused_with_the_option_that_fixes_it(paper_dict):
    paper_dict["step"] = 1e-12
    experiment = experiment_from_dict(paper_dict)
    with pytest.raises(ExperimentError, match=r"duration / step: a run records 2000000000001 "
                                              r"points x \d+ values, about [\d.]+ TB "
                                              r"\(2 at once\), more than the .* of memory "
                                              r"available; record "
                                              r"every k-th step with 'outputs: "
                                              r"\{record_every: \d+\}'"):
        run_experiment(experiment)


def test_record_every_bounds_the_recording(paper_dict):
    paper_dict.update(duration=1.0, outputs={"plots": [], "record_every": 7})
    experiment = experiment_from_dict(paper_dict)
    need = memory_need(experiment)
    assert need.points == 1000 // 7 + 2 and check_memory(experiment) == need
    result = run_experiment(experiment)
    for run in result.runs:
        t = run.recording.time
        assert len(t) == need.points and t[1] == pytest.approx(0.007)
        assert t[-1] == pytest.approx(1.0) and run.status == "ok"


def _held_bytes(arrays) -> int:
    """Bytes of the distinct buffers under ``arrays`` (views count once, with their base)."""
    roots = {}
    for a in arrays:
        while a.base is not None:
            a = a.base
        roots[id(a)] = a
    return sum(memoryview(a).nbytes for a in roots.values())


@pytest.mark.parametrize("execution", ["native", "python"])
@pytest.mark.parametrize("isolated", [True, False], ids=["isolated", "in process"])
def test_a_recording_holds_8_bytes_per_recorded_value_and_point(paper_dict, isolated,
                                                                  execution):
    """Issue 15: the memory of a run's recording is what it records (7 signals and the
    time: 64 B per point; it was 176 B). Isolated runs (the default) hand over exactly
    that; in process, the recorder's table, which copies the buffers the recorded ports
    lie in whole (one copy per buffer and step), also holds the reference's qdd_d and the
    plant's qdd (80 B per point)."""
    unrecorded = 0 if isolated else 2
    paper_dict.update(duration=0.5, execution=execution, outputs={"plots": []},
                      process={"isolated": isolated})
    for run in run_experiment(experiment_from_dict(paper_dict)).runs:
        rec = run.recording
        values = sum(v.shape[1] for v in rec.signals.values())
        assert len(rec) == 501 and values == 7, (len(rec), list(rec.signals))
        held = _held_bytes([rec.time, *rec.signals.values()])
        assert held == 8 * (values + unrecorded + 1) * 501


def test_the_run_command_states_the_memory_need(tmp_path, paper_dict):
    paper_dict.update(duration=0.05, outputs={"plots": [], "report": False})
    proc = cli("run", write(tmp_path, paper_dict), "-o", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    assert "memory: 2 run(s) recording 51 points x 9 values, about" in proc.stdout


def zip_with(path, members: dict[str, int]):
    """A ZIP of members of the given sizes (zeros: they compress to almost nothing)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", "<fmiModelDescription/>")
        for name, size in members.items():
            zf.writestr(name, b"\0" * size)
    return path


def test_a_zip_bomb_is_refused_before_extraction(tmp_path):
    bomb = zip_with(tmp_path / "bomb.fmu", {"resources/zeros.bin": 50 * 1024**2})
    assert bomb.stat().st_size < 200_000
    target = tmp_path / "x"
    target.mkdir()
    with pytest.raises(FMUError, match=r"bomb.fmu': refused: its members would take 50.0 MB "
                                       r"extracted, more than the limit of 10.0 MB"):
        extract_archive(open_archive(bomb), target, max_bytes=10 * 1024**2)
    assert list(target.iterdir()) == []
    assert extract_archive(open_archive(bomb), target) == target.resolve()  # default limit
