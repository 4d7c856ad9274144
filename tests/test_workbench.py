"""Studies, case identity, resumable runs, failures, netCDF results and the CLI."""
import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

import solver
from workbench import store
from workbench.analysis import VERSION as ANALYSIS_VERSION
from workbench.cli import _stored_study, main
from workbench.runner import run_study
from workbench.study import (StudyError, case_id, estimate_cost, load_studies, load_study, numerics_changes,
                             step_cost_us)
from workbench.tables import case_table

from conftest import flume_study


def tiny(tmp_path, duration=0.5, extra=""):
    return flume_study(tmp_path, duration=duration, extra=extra)


def test_case_ids_are_stable_and_float_normalised():
    a = case_id({"epsilon": 0.3, "l0": 0.01})
    assert a == case_id({"l0": 0.01, "epsilon": 0.30000000000000004})
    assert a != case_id({"epsilon": 0.31, "l0": 0.01})


@pytest.mark.parametrize("scene, setting, moves", [
    ('wall', 'tip_crossing = 0.5', False),      # a curtain-only setting: no curtain, same case
    ('curtain', 'tip_crossing = 0.5', True),
    ('wall', 'surface_ramp = 0.001', True),
    ('wall', 'curtain_dummies = "behind"', False),
    ('curtain', 'curtain_dummies = "behind"', True),
    ('curtain', 'curtain_dummies = "all"', False),   # the default: kept curtain runs keep their ids
])
def test_a_case_id_moves_with_the_settings_that_act_on_its_scene(tmp_path, scene, setting, moves):
    ids = []
    for numerics in ("", setting):
        path = tmp_path / f"s{len(ids)}.toml"
        fixed = "depth = 0.2\nepsilon = 0.3\n" + ("immersion = 0.5\n" if scene == "curtain" else "")
        path.write_text(f'[study]\nname = "s"\nscene = "{scene}"\n[scene]\n{fixed}[numerics]\n{numerics}\n')
        ids.append(load_study(str(path)).cases[0].case_id)
    assert (ids[0] != ids[1]) == moves


def test_a_wall_study_with_a_nearer_toe_runs_a_shorter_flume_and_other_cases(tmp_path):
    """[scene] toe moves the crest and sizes the flume and the run; without it the case
    is the paper rule's, with the id its kept run had before the key existed (the eps =
    0.3 wall at paper fidelity in benchmarks/results/paper_runs, run before 1e-3 moved in,
    and before the volume hold, which the study pins off as that run had it)."""
    cases = []
    for toe in ("", "toe = 1e-3\n"):
        path = tmp_path / f"w{len(cases)}.toml"
        path.write_text(f'[study]\nname = "w"\nscene = "wall"\nfidelity = "paper"\n[scene]\ndepth = 1.0\n'
                        f'epsilon = 0.3\n{toe}[numerics]\nvolume_hold = 0.0\n')
        cases.append(load_study(str(path)).cases[0])
    paper, near = cases
    assert paper.case_id == "0f897bd09db4"
    assert near.case_id != paper.case_id
    assert near.scene().flume_length < 0.65 * paper.scene().flume_length
    assert near.duration < paper.duration


def test_a_wall_run_ends_after_arrival_tau_past_the_crests_arrival(tmp_path):
    """[study] after_arrival shortens a wall study's sized run by the tau it leaves out;
    it is refused for other scenes, beside a duration and below the 6 tau Fig 3 draws."""
    text = '[study]\nname = "w"\nscene = "{}"\n{}[scene]\ndepth = 1.0\nepsilon = 0.3\n{}'
    path = tmp_path / "w.toml"
    durations = []
    for head in ("", "after_arrival = 8.0\n"):
        path.write_text(text.format("wall", head, ""))
        durations.append(load_study(str(path)).cases[0].duration)
    assert durations[0] - durations[1] == pytest.approx(7.0 * np.sqrt(1.0 / 9.81), rel=1e-9)
    for kind, head, scene in (("curtain", "after_arrival = 8.0\n", "immersion = 0.5\n"),
                              ("wall", "after_arrival = 5.0\n", ""),
                              ("wall", "after_arrival = 8.0\nduration = 5.0\n", "")):
        path.write_text(text.format(kind, head, scene))
        with pytest.raises(StudyError, match=r"\[study\] after_arrival = .*>= 6 tau"):
            load_study(str(path))


def test_numerics_changes_from_the_command_line_are_typed_and_checked():
    assert numerics_changes(["tip_crossing=0", "dummy_layers=4", "source=density"]) == {
        "tip_crossing": 0.0, "dummy_layers": 4, "source": "density"}
    for bad in ("tip_crossings=0", "tip_crossing"):
        with pytest.raises(StudyError, match="expected key=value"):
            numerics_changes([bad])


def test_the_shipped_studies_expand_to_the_papers_grids():
    curtain = load_study("curtain_sweep")
    assert len(curtain.cases) == 8
    assert sorted({c.values["immersion"] for c in curtain.cases}) == [0.0, 0.25, 0.5, 0.75]
    assert all(c.values["depth"] == 0.2 and c.values["curtain_x"] == 4.0 for c in curtain.cases)
    wall = load_study("wall_reflection")
    eps = [c.values["epsilon"] for c in wall.cases]
    assert min(eps) == 0.05 and max(eps) == 0.75
    assert len({c.case_id for c in wall.cases}) == len(wall.cases)
    paper = load_study("curtain_sweep", fidelity="paper")
    assert all(c.scene().spacing == pytest.approx(0.01) for c in paper.cases)


@pytest.mark.parametrize("text, message", [
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\nepsilon = 0.3\nwidth = 3\n', "[scene] unknown key 'width'"),
    ('[study]\nscene = "pool"\n', "scene = 'pool'"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = "deep"\nepsilon = 0.3\n', "[scene] depth = 'deep': expected float"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\n[grid]\nepsilon = [0.3, 0.9]\n', "[grid] epsilon = 0.9"),
    ('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\n[grid]\nepsilon = 0.3\n', "expected a non-empty list"),
    ('[study]\nscene = "curtain"\n[scene]\nepsilon = 0.3\n', "immersion is required"),
])
def test_malformed_study_files_name_file_and_key(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(StudyError) as err:
        load_study(str(p))
    assert str(p) in str(err.value) and message in str(err.value)
    assert "\n" not in str(err.value)


def test_cli_reports_a_bad_study_in_one_line(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\nepsilon = 0.3\nwidth = 3\n')
    assert main(["study", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "width" in err


def test_rerun_does_nothing_and_a_deleted_result_reruns_exactly_that_case(tmp_path, capsys):
    root = store.workspace_root()
    study = load_study(str(tiny(tmp_path)))
    records = run_study(study, root, jobs=2)
    assert sorted(r["status"] for r in records) == ["done", "done"]
    for case in study.cases:                        # the dry run's estimate, against the run
        ran = next(r for r in records if r["case_id"] == case.case_id)
        # the CPU of the process that ran the case, not of the parent that waited for it
        assert store.core_share(ran) > 0.1
        cost = estimate_cost(case, store.measured_costs(root))
        assert cost["particles"] == ran["n_particles"]
        assert cost["steps"] == pytest.approx(ran["n_steps"], rel=0.3)
        other = next(r for r in records if r["case_id"] != case.case_id)
        assert cost["us"] == pytest.approx(other["us_per_particle_step"])   # the other case's, as it ran
    # at another smoothing length the pairs per particle differ: the measured cost is not reused
    smoother = load_study(str(flume_study(tmp_path, name="smoother", extra="[numerics]\nh_over_l0 = 1.3")))
    for c in smoother.cases:   # the default's scaling by the pairs, not this machine's timing of h/l0 = 2
        scene = c.scene()
        assert estimate_cost(c, store.measured_costs(root))["us"] == pytest.approx(
            step_cost_us(scene.depth / scene.spacing, (), 1.3))
    # nor at the same l0 in a deeper flume: twice the particles per depth, another working set
    deeper = flume_study(tmp_path, name="deeper").read_text().replace("depth = 0.1", "depth = 0.2")
    (tmp_path / "deeper.toml").write_text(deeper + f"l0 = [{study.cases[0].scene().spacing!r}]\n")
    case = load_study(str(tmp_path / "deeper.toml")).cases[0]
    assert estimate_cost(case, store.measured_costs(root))["us"] == pytest.approx(step_cost_us(24.0))
    assert run_study(study, root, jobs=2) == []
    assert "nothing to run" in capsys.readouterr().err
    twin = flume_study(tmp_path, name="twin")  # the same cases under another name: copied, so free
    assert main(["study", str(twin), "--dry-run"]) == 0
    assert "0 of 2 cases to run, ~0.0 core-minutes" in capsys.readouterr().out
    victim = study.cases[1]
    (store.case_dir(root, "tiny", victim.case_id) / "result.nc").unlink()
    again = run_study(study, root, jobs=2)
    assert [r["case_id"] for r in again] == [victim.case_id]

    ds = xr.open_dataset(store.case_dir(root, "tiny", victim.case_id) / "result.nc")
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds.eta.dims == ("gauge", "t") and ds.eta.attrs["units"] == "m"
    assert ds.force.attrs["units"] == "N m-1"
    for name in ds.variables:
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
    assert float(ds.epsilon) == victim.values["epsilon"]
    assert json.loads(ds.attrs["statepoint"])["epsilon"] == victim.values["epsilon"]
    assert "git" in ds.attrs["source"]
    record = json.loads((store.case_dir(root, "tiny", victim.case_id) / "record.json").read_text())
    assert record["provenance"]["dependencies"]["numba"] != "missing"
    assert record["n_particles"] > 0 and record["n_steps"] > 0 and record["threads"] >= 1
    # every case records its conservation: the volume holds within 0.5%; the energy rises by
    # 1.4% of the wave's at this draft spacing, 0.5 s in (measured; 6.0% with the mixed
    # source's density term at r*, which lifted the water column: ``Numerics.source``)
    assert abs(record["metrics"]["volume_change"]) < 5e-3
    assert 0.0 < record["metrics"]["energy_rise"] < 0.03 and abs(record["metrics"]["energy_loss"]) < 0.03

    summary = xr.open_dataset(root / "tiny" / "summary.nc")
    assert summary.amplitude_ratio.dims == ("epsilon",)
    assert np.isfinite(summary.amplitude_ratio).all()
    assert summary.celerity.attrs["units"] == "m s-1"


def test_the_estimate_reads_the_cost_of_cases_that_had_their_cores(tmp_path):
    """A case that shared its cores with other runs cost more per particle-step than the
    machine does; the estimate leaves it out while the spacing has another case that ran
    alone, and reads it when it is the only other one."""
    root = tmp_path / "ws"
    case = load_study(str(tiny(tmp_path))).cases[0]
    scene = case.scene()

    def done(cid, us, cpu, end, threads=1):
        folder = store.case_dir(root, "s", cid)
        store.write_json(folder / "statepoint.json", {"kind": case.kind, "depth": scene.depth})
        store.write_json(folder / "record.json", {"case_id": cid, "status": "done", "end": end, "l0": scene.spacing,
                                                  "us_per_particle_step": us, "wall_seconds": 100.0,
                                                  "solver_seconds": 90.0, "cpu_seconds": cpu, "threads": threads})

    def estimate():
        return estimate_cost(case, store.measured_costs(root))["us"]

    done("shared", 9.0, 50.0, "2026-01-02")      # half of its core: beside another run
    assert store.core_share(store.read_json(store.case_dir(root, "s", "shared") / "record.json")) == 0.5
    assert estimate() == pytest.approx(9.0)      # the only one: read as it ran
    done(case.case_id, 3.0, 100.0, "2026-01-03")  # the case itself, had it run: never its own estimate
    assert estimate() == pytest.approx(9.0)
    done("two_threads", 4.0, 170.0, "2026-01-01", threads=2)   # 85% of two cores
    assert estimate() == pytest.approx(4.0)
    done("before", 5.0, None, "2026-01-04")       # a record from before the CPU time was kept
    assert estimate() == pytest.approx(4.5)      # the median of the two that had their cores


def test_a_failing_case_is_recorded_and_retried(tmp_path, capsys):
    root = store.workspace_root()
    path = tiny(tmp_path, extra="courant = [0.1, 8.0]")
    study = load_study(str(path))
    records = run_study(study, root, jobs=2)
    failed = [r for r in records if r["status"] == "failed"]
    assert len(failed) == 2 and len(records) == 4       # courant = 8 blows up, for both amplitudes
    assert all("simulation stopped" in r["reason"] for r in failed)
    assert main(["status", str(path)]) == 0
    table = capsys.readouterr().out
    assert table.count("failed") == 2 and "simulation stopped" in table
    assert run_study(study, root) == []                  # failed cases are not retried by default
    retried = run_study(study, root, retry_failed=True)
    assert sorted(r["case_id"] for r in retried) == sorted(r["case_id"] for r in failed)


def test_a_killed_run_keeps_finished_cases_and_resumes(tmp_path):
    root = tmp_path / "ws"
    path = tiny(tmp_path, duration=0.6, extra="l0 = [0.0125, 0.0124, 0.0123]")
    cmd = [sys.executable, "-m", "workbench.cli", "--workspace", str(root), "study", str(path), "--jobs", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    cases = root / "tiny" / "cases"
    while time.time() < deadline and len(list(cases.glob("*/result.nc"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {p.parent.name for p in cases.glob("*/result.nc")}
    assert len(finished) >= 2
    for p in cases.glob("*/result.nc"):
        assert store.open_result(p) is not None          # every result there is whole
    study = load_study(str(path))
    resumed = run_study(study, root, jobs=2)
    assert {r["case_id"] for r in resumed}.isdisjoint(finished)
    assert len(finished) + len(resumed) == len(study.cases)


def test_a_second_run_on_the_same_workspace_is_refused(tmp_path):
    root = store.workspace_root()
    study = load_study(str(tiny(tmp_path)))
    with store.StudyLock(root, "tiny"):
        with pytest.raises(RuntimeError, match="in use by pid"):
            run_study(study, root)


def test_dask_cluster_gives_the_same_results_as_local_joblib(tmp_path):
    distributed = pytest.importorskip("distributed")
    study = load_study(str(tiny(tmp_path, duration=0.15)))
    local_root, dask_root = tmp_path / "local", tmp_path / "dask"
    run_study(study, local_root, jobs=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        records = run_study(study, dask_root, scheduler=cluster.scheduler_address)
    assert sorted(r["status"] for r in records) == ["done", "done"]
    for case in study.cases:
        a = store.open_result(store.case_dir(local_root, "tiny", case.case_id) / "result.nc")
        b = store.open_result(store.case_dir(dask_root, "tiny", case.case_id) / "result.nc")
        np.testing.assert_allclose(a.eta.values, b.eta.values, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.force.values, b.force.values, rtol=0, atol=1e-9, equal_nan=True)


def test_dry_run_lists_cases_with_cost(tmp_path, capsys):
    assert main(["study", "curtain_sweep", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert out.count("pending") == 8 and "core-minutes" in out


CURTAIN_TEXT = """[study]
scene = "curtain"
[scene]
depth = 0.2
length = 8.2
curtain_x = 4.0
epsilon = 0.3
[grid]
immersion = [0.0, 0.5]
"""


def test_a_flume_too_short_for_its_run_is_flagged_before_it_runs(tmp_path, capsys):
    """The far wall's reflection of the wave's front must reach no gauge before the run
    ends: at 7.2 m (eps = 0.3) it reached the transmitted gauges in the run's last fifth
    (records 0.4 d off a 10 m flume's); the shipped 8.2 m is long enough."""
    short = tmp_path / "short.toml"
    short.write_text(CURTAIN_TEXT.replace("length = 8.2", "length = 7.2"))
    assert main(["study", str(short), "--dry-run", "--workspace", str(tmp_path / "ws")]) == 0
    err = capsys.readouterr().err
    assert err.count("warning: [short]") == 2 and "x = 6.4 m" in err and "length >= 8.01 m" in err
    shipped = load_study("curtain_sweep")
    assert all(c.values["length"] == 8.2 and c.far_wall_note() == "" for c in shipped.cases)
    flat = tmp_path / "flat.toml"  # a flat flume's far wall as well: 3 d of run-out past the last gauge
    flat.write_text('[study]\nscene = "flume"\n[scene]\ndepth = 0.2\nepsilon = 0.3\nlength = 6.0\n'
                    'gauges = [2.0, 5.4]\n[grid]\nl0 = [0.02]\n')
    assert "length >= " in load_study(str(flat)).cases[0].far_wall_note()


SUITE = """[suite]
name = "trade"
[part.wall.study]
scene = "wall"
fidelity = "paper"
[part.wall.scene]
depth = 1.0
epsilon = 0.3
[part.wall.grid]
courant = [0.1, 0.2]
[part.curtain.study]
scene = "curtain"
[part.curtain.grid]
epsilon = [0.3]
immersion = [0.5, 0.75]
[part.again.study]
scene = "wall"
[part.again.scene]
depth = 1.0
epsilon = 0.3
l0 = 0.05
"""


def test_a_suite_holds_studies_of_different_scenes_and_counts_a_shared_case_once(tmp_path, capsys):
    p = tmp_path / "trade.toml"
    p.write_text(SUITE)
    wall, curtain, again = load_studies(str(p))
    assert (wall.name, curtain.name, again.name) == ("trade-wall", "trade-curtain", "trade-again")
    assert (wall.kind, curtain.kind) == ("wall", "curtain") and len(wall.cases) == 2 and len(curtain.cases) == 2
    assert again.cases[0].case_id == wall.cases[0].case_id       # paper fidelity, d = 1 m: l0 = 5 cm, C = 0.1
    assert main(["study", str(p), "--dry-run", "--workspace", str(tmp_path / "ws")]) == 0
    out = capsys.readouterr().out
    each = {c.case_id: estimate_cost(c)["core_seconds"] for s in (wall, curtain) for c in s.cases}
    assert f"suite {p}: 3 studies, ~{sum(each.values()) / 60:.1f} core-minutes" in out
    assert main(["study", str(p), "--dry-run", "--part", "curtain", "--workspace", str(tmp_path / "ws")]) == 0
    out = capsys.readouterr().out
    assert out.count("pending") == 2 and "suite" not in out and all(c.case_id in out for c in curtain.cases)
    assert main(["study", str(p), "--dry-run", "--part", "pier", "--workspace", str(tmp_path / "ws")]) == 2
    assert "--part pier: " in (err := capsys.readouterr().err) and "its parts: wall, curtain, again" in err
    bad = tmp_path / "bad.toml"
    bad.write_text(SUITE.replace("courant = [0.1, 0.2]", "courant = [0.1, -0.2]"))
    with pytest.raises(StudyError, match=r"bad.toml \[part.wall\]: \[grid\] courant = -0.2"):
        load_studies(str(bad))
    assert main(["status", str(p), "--workspace", str(tmp_path / "ws")]) == 2
    assert "is a suite of 3 studies; name one of them: trade-wall" in capsys.readouterr().err


def test_a_suites_numerics_are_every_parts_under_its_own_and_its_grid(tmp_path):
    """A suite's [numerics] pins a scheme for all its parts (the trade study keeps the
    scheme its stored ladders measured): a part's own numerics and grid still win."""
    p = tmp_path / "trade.toml"
    p.write_text(SUITE.replace('[part.wall.study]', '[numerics]\ndensity_relaxation = 0.3\ncourant = 0.3\n'
                               '[part.wall.study]')
                 + '[part.again.numerics]\ndensity_relaxation = 0.2\n')
    wall, curtain, again = load_studies(str(p))
    assert [c.values["courant"] for c in wall.cases] == [0.1, 0.2]          # the grid's
    assert {c.values["density_relaxation"] for c in wall.cases + curtain.cases} == {0.3}
    assert {c.values["courant"] for c in curtain.cases} == {0.3}
    assert again.cases[0].values["density_relaxation"] == 0.2               # the part's own
    (tmp_path / "plain.toml").write_text(SUITE)
    plain, = load_studies(str(tmp_path / "plain.toml"), parts=["again"])
    assert plain.cases[0].case_id != again.cases[0].case_id                 # the scheme is in the id
    bad = tmp_path / "bad.toml"
    bad.write_text(SUITE.replace('[part.wall.study]', '[numerics]\ndensity_relax = 0.3\n[part.wall.study]'))
    with pytest.raises(StudyError, match=r"\[numerics\] unknown key 'density_relax'"):
        load_studies(str(bad))


def test_status_of_a_suite_part_replays_the_fidelity_it_ran_at_and_no_other_parts(tmp_path, capsys):
    p = tmp_path / "edges.toml"
    p.write_text(SUITE + """[part.deep.study]
scene = "curtain"
fidelity = "paper"
[part.deep.scene]
epsilon = 0.3
immersion = 0.9
""")   # 0.9 leaves one particle under the tip at draft: refused there, not at paper
    ws = tmp_path / "ws"
    again, = load_studies(str(p), parts=["again"])          # its own fidelity, draft (with an l0)
    curtain, = load_studies(str(p), "paper", parts=["curtain"])  # run as --fidelity paper
    for study in (again, curtain):
        store.save_study(ws, study)
    with pytest.raises(StudyError, match=r"\[part.deep\].*fewer than 2 particles"):
        load_studies(str(p), "draft")
    assert main(["status", "trade-again", "--workspace", str(ws)]) == 0
    assert again.cases[0].case_id in capsys.readouterr().out
    assert main(["status", "trade-curtain", "--workspace", str(ws)]) == 0
    out = capsys.readouterr().out
    assert all(c.case_id in out for c in curtain.cases) and " 0.010 " in out  # l0 = d/20, not draft's d/12


def test_a_study_named_by_its_file_reads_back_from_the_workspace(tmp_path, capsys):
    """A study file without a name in [study] is named by its file's stem; status, list and
    reanalyse find its cases from the workspace's saved copy (they read it as pending when
    the copy's own file name, study.json, named it)."""
    root = store.workspace_root()
    text = flume_study(tmp_path, name="unnamed", eps="[0.3]").read_text().replace('name = "unnamed"\n', "")
    (tmp_path / "unnamed.toml").write_text(text)
    assert "name =" not in text
    record, = run_study(load_study(str(tmp_path / "unnamed.toml")), root, jobs=1)
    capsys.readouterr()
    assert main(["status", "unnamed", "--format", "csv"]) == 0
    out = capsys.readouterr().out
    assert record["case_id"] in out and ",done," in out and "pending" not in out
    assert main(["list"]) == 0
    assert "unnamed: 1 done" in capsys.readouterr().out


def test_a_saved_study_expands_to_the_cases_it_ran_after_a_numerics_default_moves(tmp_path, capsys):
    """status, report and reanalyse re-expand a workspace's saved study text against the
    Numerics defaults it ran with (kept in study.json), not today's: a default moved since
    does not turn its cases into others, and a late setting (in a case id only away from its
    default) stays out of the ids as it did then while the cases keep its value."""
    ws = tmp_path / "ws"
    study = load_study(str(flume_study(tmp_path, eps="[0.2, 0.3]")))
    store.save_study(ws, study)
    path = ws / study.name / "study.json"
    saved = json.loads(path.read_text())
    assert saved["numerics_defaults"]["density_relaxation"] == solver.Numerics().density_relaxation
    # as if it had run when density_relaxation (in every id) and rate_courant (late) defaulted to 0.3
    then = dict(saved["numerics_defaults"], density_relaxation=0.3, rate_courant=0.3)
    assert then != saved["numerics_defaults"]
    path.write_text(json.dumps(dict(saved, numerics_defaults=then)))
    pinned = load_study(str(flume_study(tmp_path, name="pinned", extra="[numerics]\ndensity_relaxation = 0.3")))
    ran = [c.case_id for c in pinned.cases]
    assert set(ran).isdisjoint(c.case_id for c in study.cases)
    stored = _stored_study(ws, study.name, None)
    assert [c.case_id for c in stored.cases] == ran
    assert all(c.scene().numerics.rate_courant == 0.3 and c.scene().numerics.density_relaxation == 0.3
               for c in stored.cases)
    assert main(["status", study.name, "--workspace", str(ws), "--format", "csv"]) == 0
    out = capsys.readouterr().out
    assert all(i in out for i in ran)
    # a study saved before study.json kept the defaults reads against today's
    path.write_text(json.dumps({k: v for k, v in saved.items() if k != "numerics_defaults"}))
    assert [c.case_id for c in _stored_study(ws, study.name, None).cases] == [c.case_id for c in study.cases]


def test_a_study_saved_before_a_numerics_setting_existed_expands_to_the_cases_it_ran(tmp_path):
    """A setting added with a default that changes results (``study.ADDED_NUMERICS``:
    volume_hold) is in a case's id away from the value that gives the scheme before it, so
    today's cases are new ones; a study saved before the setting existed resolves it to
    that value, and its cases keep the ids they ran under."""
    from workbench.study import ADDED_NUMERICS
    ws = tmp_path / "ws"
    study = load_study(str(flume_study(tmp_path, eps="[0.2, 0.3]")))
    store.save_study(ws, study)
    path = ws / study.name / "study.json"
    saved = json.loads(path.read_text())
    then = {k: v for k, v in saved["numerics_defaults"].items() if k not in ADDED_NUMERICS}
    path.write_text(json.dumps(dict(saved, numerics_defaults=then)))
    before = load_study(str(flume_study(tmp_path, name="before", extra="[numerics]\nvolume_hold = 0.0")))
    assert set(c.case_id for c in before.cases).isdisjoint(c.case_id for c in study.cases)
    stored = _stored_study(ws, study.name, None)
    assert [c.case_id for c in stored.cases] == [c.case_id for c in before.cases]
    assert all(c.scene().numerics.volume_hold == 0.0 for c in stored.cases)
    assert all(c.scene().numerics.volume_hold == solver.Numerics().volume_hold > 0.0 for c in study.cases)


def test_reanalyse_recomputes_stored_metrics_from_the_series_and_keeps_the_budget(tmp_path, capsys):
    """A stored metric from an older analysis (here: overwritten) is replaced by the one the
    stored series give; the budget metrics, which need series the result lacks, are kept;
    the case says it was reanalysed; a second pass changes nothing."""
    root = store.workspace_root()
    study = load_study(str(flume_study(tmp_path, eps="[0.3]")))
    record, = run_study(study, root, jobs=1)
    folder = store.case_dir(root, "tiny", record["case_id"])
    right = record["metrics"]["celerity"]
    ds = store.open_result(folder / "result.nc")
    ds["celerity"] = ds["celerity"] * 0 + 1.5 * right
    ds["energy_rise"] = ds["energy_rise"] * 0 + 0.5
    store.write_result(folder / "result.nc", ds)
    assert record["analysis_version"] == ANALYSIS_VERSION
    stale = dict(record, metrics=dict(record["metrics"], celerity=1.5 * right))
    del stale["analysis_version"]                   # as a case run before the versions were recorded
    store.write_json(folder / "record.json", stale)
    assert "workbench reanalyse tiny" in case_table(root, study)["note"][0]
    capsys.readouterr()
    assert main(["reanalyse", "tiny"]) == 0
    out = capsys.readouterr().out
    assert f"celerity {1.5 * right:.4g} -> {right:.4g}" in out and "1 of 1 cases changed" in out
    ds = xr.open_dataset(folder / "result.nc")
    assert float(ds.celerity) == pytest.approx(right, rel=1e-12) and float(ds.energy_rise) == 0.5
    assert ds.celerity.attrs["units"] == "m s-1" and "reanalyse" in ds.attrs["history"]
    again = json.loads((folder / "record.json").read_text())
    assert again["metrics"]["celerity"] == pytest.approx(right, rel=1e-12)
    assert again["metrics"]["volume_change"] == record["metrics"]["volume_change"]
    assert again["metrics_recomputed"]["git"]["commit"] and again["analysis_version"] == ANALYSIS_VERSION
    assert "reanalyse" not in case_table(root, study)["note"][0]
    assert xr.open_dataset(root / "tiny" / "summary.nc").celerity.values.ravel()[0] == pytest.approx(right, rel=1e-12)
    assert main(["reanalyse", "tiny"]) == 0
    assert "0 of 1 cases changed" in capsys.readouterr().out
    # a case whose metrics the new analysis leaves alone is only stamped: its result is not rewritten
    store.write_json(folder / "record.json", {k: v for k, v in again.items() if k != "analysis_version"})
    written = (folder / "result.nc").stat().st_mtime_ns
    assert main(["reanalyse", "tiny"]) == 0
    assert "0 of 1 cases changed" in capsys.readouterr().out
    assert json.loads((folder / "record.json").read_text())["analysis_version"] == ANALYSIS_VERSION
    assert (folder / "result.nc").stat().st_mtime_ns == written


def test_help_explains_every_verb_with_an_example(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    for verb in ("workbench study", "workbench status", "workbench show", "workbench reanalyse"):
        assert verb in text


def test_the_time_step_speed_of_a_finer_spacing_follows_the_ladders_trend():
    """The dry run's time-step speed at a spacing not yet run: fitted over the done
    spacings where the speed rises with d/l0 (the curtain ladder's did: a finer rung
    resolves faster flow and takes more steps), else the nearest spacing's."""
    from workbench.study import WAVE_SPEED_PER_EPSILON, wave_speed
    rising = {12.0: [0.95, 0.97], 20.0: [1.10], 28.0: [1.18]}  # the curtain ladder at eps 0.6
    at40 = wave_speed("curtain", 40.0, rising)
    assert 1.25 < at40 < 1.33  # the d/40 run's was 1.29; the median of all would say 1.10
    assert wave_speed("curtain", 20.0, rising) == 1.10
    falling = {8.0: [1.18], 10.0: [1.05], 20.0: [0.93], 30.0: [0.95]}  # the wall ladder at eps 0.3
    assert wave_speed("wall", 40.0, falling) == 0.95
    assert wave_speed("wall", 40.0, {}) == WAVE_SPEED_PER_EPSILON["wall"]


def test_a_study_hands_its_costliest_cases_to_the_workers_first(tmp_path, monkeypatch):
    """The cases go to the workers by estimated cost, the largest first (here the larger
    wave's: more steps), not in the grid's order, so that the cores idle less at the end."""
    from workbench import runner
    study = load_study(str(flume_study(tmp_path, eps="[0.1, 0.3, 0.2]")))
    handed = []

    def execute(todo, root, n_jobs, scheduler):
        handed.extend(c.values["epsilon"] for c in todo)
        return iter(())

    monkeypatch.setattr(runner, "_execute", execute)
    run_study(study, tmp_path, jobs=2, out=io.StringIO())
    costs = [estimate_cost(c)["core_seconds"] for c in study.cases]
    assert [c.values["epsilon"] for c in study.cases] == [0.1, 0.3, 0.2] and costs[1] > costs[2] > costs[0]
    assert handed == [0.3, 0.2, 0.1]


def test_the_progress_bar_reads_its_eta_from_the_estimate_until_the_cases_have_moved(tmp_path):
    """Before any simulated time (the workers compiling) the work done is ~0 and a rate
    read from it is meaningless: the ETA is the estimated cost on the jobs, marked so;
    once a twentieth of the work is done it is the rate's."""
    from workbench.runner import PROGRESS_FILE, ProgressBar
    study = load_study(str(tiny(tmp_path)))
    out = io.StringIO()
    bar = ProgressBar(tmp_path, study, study.cases, out, jobs=2)
    estimate = sum(bar.cost.values()) / 2 / 60
    folders = [store.case_dir(tmp_path, study.name, c.case_id) for c in study.cases]
    for folder in folders:
        store.write_json(folder / PROGRESS_FILE, {"t": 0.001, "duration": 0.5})
    bar.draw()
    early = out.getvalue().rsplit("ETA", 1)[1]
    assert "(estimated)" in early
    assert float(early.split()[0].lstrip("~")) == pytest.approx(estimate, abs=0.06)
    bar.started -= 60.0  # a minute on, half of the work done
    for folder in folders:
        store.write_json(folder / PROGRESS_FILE, {"t": 0.25, "duration": 0.5})
    bar.draw()
    late = out.getvalue().rsplit("ETA", 1)[1]
    assert "estimated" not in late and float(late.split()[0]) == pytest.approx(1.0, abs=0.06)
