"""Faults a new user found (issue 12), each reproduced: signals stop a run, failures are not
hidden, a killed case is not 'running', bad values are refused before anything runs,
Dask runs cases on the cluster, show/list/status behave, the files pass the CF checker."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from workbench import store
from workbench.cli import main
from workbench.runner import run_study, select_cases
from workbench.study import StudyError, load_study

from conftest import flume_study

def flume(tmp_path, name="tiny", duration=0.2, eps="[0.2, 0.3]", extra=""):
    return flume_study(tmp_path, name=name, duration=duration, eps=eps, extra=extra)


def wait_for(predicate, seconds=240):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.2)
    return False


@pytest.mark.parametrize("sig, jobs, group", [(signal.SIGINT, 1, False), (signal.SIGINT, 2, True),
                                              (signal.SIGTERM, 2, False)])
def test_a_signal_stops_the_whole_run_and_a_rerun_redoes_the_interrupted_cases(tmp_path, sig, jobs, group):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it, or to the process) and
    SIGTERM stop the run within seconds, exit 130, and record the cases in flight as
    interrupted (not failed); the next run picks them up."""
    root = tmp_path / "ws"
    path = flume(tmp_path, duration=3.0, eps="[0.2, 0.25, 0.3]")
    cmd = [sys.executable, "-m", "workbench.cli", "study", str(path), "--jobs", str(jobs), "--workspace", str(root),
           "--no-report"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    cases = root / "tiny" / "cases"
    assert wait_for(lambda: any((p / "progress.json").is_file() for p in cases.glob("*"))), "no case started"
    os.killpg(proc.pid, sig) if group else proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)        # a run that ignored the signal would hang here
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    records = [json.loads(p.read_text()) for p in cases.glob("*/record.json")]
    assert records and all(r["status"] in ("interrupted", "done") for r in records)
    assert any(r["status"] == "interrupted" for r in records)
    assert not list(cases.glob("*/progress.json"))
    study = load_study(str(path))
    interrupted = {r["case_id"] for r in records if r["status"] == "interrupted"}
    assert interrupted <= {c.case_id for c in select_cases(root, study, retry_failed=False)}


def test_a_rerun_with_failed_cases_says_so_and_exits_non_zero(tmp_path, capsys):
    path = flume(tmp_path, duration=0.1, extra="courant = [8.0]")
    assert main(["study", str(path), "--no-report"]) == 1
    capsys.readouterr()
    assert main(["study", str(path), "--no-report"]) == 1
    err = capsys.readouterr().err
    assert "2 of them failed" in err and "--retry-failed" in err


def test_a_killed_case_reads_interrupted_and_its_stale_progress_is_ignored(tmp_path):
    root = store.workspace_root()
    study = load_study(str(flume(tmp_path, duration=0.05)))
    victim = study.cases[0]
    folder = store.case_dir(root, "tiny", victim.case_id)
    store.write_json(folder / "record.json", {"case_id": victim.case_id, "status": "running"})
    store.write_json(folder / "progress.json", {"t": 0.7, "duration": 1.0, "wall": 3.0})
    assert store.case_status(root, "tiny", victim.case_id) == "interrupted"   # no live run holds the lock
    with store.StudyLock(root, "tiny"):
        assert store.case_status(root, "tiny", victim.case_id) == "running"
    records = run_study(study, root, jobs=1)
    assert victim.case_id in {r["case_id"] for r in records}
    assert not (folder / "progress.json").exists()
    assert store.case_status(root, "tiny", victim.case_id) == "done"


@pytest.mark.parametrize("section, message", [
    ('[study]\nscene = "flume"\nduration = -3.0\n[scene]\ndepth = 0.2\nepsilon = 0.3\n',
     "[study] duration = -3.0: must be > 0 s"),
    ('[study]\nscene = "flume"\nduration = 0\n[scene]\ndepth = 0.2\nepsilon = 0.3\n',
     "[study] duration = 0.0: must be > 0 s"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\n[grid]\nepsilon = [0.3, 0.3]\n',
     "[grid] epsilon = [0.3, 0.3]: 0.3 appears more than once"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\n[grid]\nepsilon = [0.3, 0.30000000000001]\n',
     "0.3 appears more than once"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\nepsilon = 0.3\n[numerics]\nppe_max_iterations = -5\n',
     "[numerics] ppe_max_iterations = -5: must be an integer >= 1"),
    ('[study]\nscene = "wall"\n[scene]\ndepth = 1.0\nepsilon = 0.3\nimmersion = 0.5\n',
     "[scene] unknown key 'immersion' for a wall scene"),
    ('[study]\nscene = "wall"\n[scene]\ndepth = 1.0\nepsilon = 0.3\n[grid]\ncurtain_x = [3.0]\n',
     "[grid] unknown key 'curtain_x' for a wall scene"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\n[grid]\nepsilon = [0.0]\n',
     "[grid] epsilon = 0.0 (case {'epsilon': 0.0}): must lie in (0, 0.78]"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = -0.2\nepsilon = 0.3\n', "[scene] depth = -0.2: must be > 0 m"),
    ('[study]\nscene = "curtain"\n[scene]\nepsilon = 0.3\nimmersion = 1.2\n', "[scene] immersion = 1.2"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\nepsilon = 0.3\n[report]\nanimate = {epsilon = 0.3}\n',
     "[report] animate = {'epsilon': 0.3}: 'epsilon' is not a [grid] key"),
])
def test_bad_values_are_refused_naming_file_section_key_and_value(tmp_path, section, message):
    p = tmp_path / "bad.toml"
    p.write_text(section)
    with pytest.raises(StudyError) as err:
        load_study(str(p))
    assert str(err.value).startswith(f"{p}: ") and message in str(err.value), str(err.value)


def test_jobs_must_be_positive(tmp_path, capsys):
    assert main(["study", str(flume(tmp_path)), "--jobs", "0"]) == 2
    assert "--jobs 0: must be >= 1" in capsys.readouterr().err


def test_dask_runs_every_case_on_a_one_thread_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    study = load_study(str(flume(tmp_path, duration=0.05)))
    root = tmp_path / "ws"
    root.mkdir()
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        records = run_study(study, root, scheduler=cluster.scheduler_address)
    assert sorted(r["status"] for r in records) == ["done", "done"]
    assert all(r["pid"] != os.getpid() for r in records)     # on the worker, not in this process


def test_an_unreachable_scheduler_is_one_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(["study", str(flume(tmp_path)), "--scheduler", "tcp://127.0.0.1:9", "--no-report"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("workbench: cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'")
    assert not any("Traceback" in line for line in err)


@pytest.fixture
def two_studies(tmp_path):
    """Two finished studies sharing a case (the same state point, eps = 0.3)."""
    root = store.workspace_root()
    a = flume(tmp_path, name="first", duration=0.05)
    assert main(["study", str(a), "--no-report"]) == 0
    b = flume(tmp_path, name="second", duration=0.05, eps="[0.3, 0.35]")
    return root, a, b


def test_identical_cases_are_computed_once_per_workspace(two_studies, capsys):
    root, a, b = two_studies
    capsys.readouterr()
    records = run_study(load_study(str(b)), root, jobs=1)
    assert [r["grid_point"]["epsilon"] for r in records] == [0.35]    # eps = 0.3 was copied from "first"
    assert "1 cases reused" in capsys.readouterr().err
    shared = load_study(str(b)).cases[0]
    rec = store.read_json(store.case_dir(root, "second", shared.case_id) / "record.json")
    assert rec["reused_from"] == f"first/cases/{shared.case_id}" and rec["study"] == "second"
    a_nc = store.open_result(store.case_dir(root, "first", shared.case_id) / "result.nc")
    b_nc = store.open_result(store.case_dir(root, "second", shared.case_id) / "result.nc")
    np.testing.assert_array_equal(a_nc.eta.values, b_nc.eta.values)


def test_show_list_and_status_work_from_the_workspace(two_studies, capsys):
    root, a, b = two_studies
    run_study(load_study(str(b)), root, jobs=1)
    a.unlink()                                                  # status needs no study file
    b.unlink()
    capsys.readouterr()
    assert main(["status", "first", "--format", "csv"]) == 0
    csv = capsys.readouterr().out.splitlines()
    assert csv[0].startswith("case_id,epsilon,status,celerity m/s,crest ratio,l0,particles,steps,wall_s")
    assert len(csv) == 3 and all(",done," in line for line in csv[1:])
    assert main(["status", "second", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["epsilon"] for r in rows] == [0.3, 0.35] and rows[0]["particles"] > 0
    assert main(["list"]) == 0
    assert capsys.readouterr().out.splitlines() == ["first: 2 done", "second: 2 done"]
    shared = [p.name for p in (root / "second" / "cases").iterdir()]
    assert main(["show", ""]) == 2                              # four cases match: no silent pick
    err = capsys.readouterr().err
    assert "matches 4 cases" in err and all(cid in err for cid in shared)
    cid = next(p.name for p in (root / "first" / "cases").iterdir() if p.name not in shared)
    assert main(["show", cid[:6]]) == 0
    assert json.loads(capsys.readouterr().out)["case_id"] == cid
    assert main(["show", "second", shared[0][:8]]) == 0
    assert json.loads(capsys.readouterr().out)["study"] == "second"


def test_workspace_is_accepted_after_the_verb_and_no_arguments_print_help(tmp_path, capsys):
    assert main([]) == 0
    assert "workbench study" in capsys.readouterr().out
    assert main(["list", "--workspace", str(tmp_path / "elsewhere")]) == 0
    assert f"no studies in workspace {tmp_path / 'elsewhere'}" in capsys.readouterr().out


def test_summary_carries_ids_status_fixed_values_units_and_the_study_file(two_studies):
    root, a, _ = two_studies
    s = xr.open_dataset(root / "first" / "summary.nc")
    assert list(s.status.values) == ["done", "done"] and len(s.case_id.values[0]) == 12
    assert s.epsilon.attrs["units"] == "1"
    assert float(s.depth) == 0.1 and s.depth.attrs["units"] == "m" and float(s.length) == 1.6
    assert s.attrs["study_file_content"] == a.read_text()


def _cf_errors(path):
    """Errors (high-priority failures) of the IOOS compliance checker at CF-1.10."""
    checker = os.path.join(os.path.dirname(sys.executable), "compliance-checker")
    out = subprocess.run([checker, "--test", "cf:1.10", "-f", "json", "-o", "-", str(path)], capture_output=True,
                         text=True, timeout=300)
    report = json.loads(out.stdout)["cf:1.10"]
    return [(r["name"], r["msgs"]) for r in report["high_priorities"] if r["value"][0] < r["value"][1]]


CF_SCENES = {
    "wall": "[scene]\ndepth = 0.1\nlength = 1.6\ncrest_x = 0.8\nepsilon = 0.3\n",
    "curtain": "[scene]\ndepth = 0.1\nlength = 2.6\ncurtain_x = 1.0\ncrest_x = 0.4\nepsilon = 0.3\n"
               "[grid]\nimmersion = [0.5]\n",
}


@pytest.mark.parametrize("kind", ["wall", "curtain"])
def test_results_and_summaries_pass_the_cf_checker(tmp_path, kind):
    pytest.importorskip("compliance_checker")
    p = tmp_path / f"cf_{kind}.toml"
    p.write_text(f'[study]\nscene = "{kind}"\nfidelity = "draft"\nduration = 0.1\n{CF_SCENES[kind]}')
    root = store.workspace_root()
    assert main(["study", str(p), "--no-report"]) == 0
    files = list((root / f"cf_{kind}" / "cases").glob("*/result.nc")) + [root / f"cf_{kind}" / "summary.nc"]
    assert len(files) == 2
    for f in files:
        assert _cf_errors(f) == [], f
