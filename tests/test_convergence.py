"""Richardson extrapolation and the grid convergence index (workbench.convergence), and the
speed-accuracy trade report of a suite: a flume ladder of spacings and a Courant knob,
run at CI size, drawn as error against cost with the exact solitary wave as reference."""
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from workbench.cli import main
from workbench.convergence import richardson
from workbench.references import exact_froude

H = np.array([1 / 40, 1 / 30, 1 / 20, 1 / 15, 1 / 10])


@pytest.mark.parametrize("p", [1.0, 1.5, 2.0, 3.0])
def test_richardson_recovers_the_limit_and_order_of_a_power_law(p):
    f0, c = 0.54, -0.9
    conv = richardson(H[::-1], f0 + c * H[::-1] ** p)  # any order of the points
    assert conv.observed
    assert conv.order == pytest.approx(p, abs=0.011)
    assert conv.estimate == pytest.approx(f0, abs=1e-4 * abs(c))
    true_error = abs(conv.values[0] - f0)
    # Roache's GCI (Fs = 1.25) bounds the finest value's error, without overstating it 3-fold
    assert true_error <= conv.error_bar <= 3.0 * true_error


def test_a_ladder_that_oscillates_or_diverges_shows_no_order():
    wobble = richardson(H, 0.5 + 0.01 * np.array([1, -1, 1, -1, 1]))
    growing = richardson(H, 0.5 - 0.02 * np.log(H / H[-1]) ** 2)  # changes grow as h shrinks
    for conv in (wobble, growing):
        assert not conv.observed
        assert conv.estimate == conv.values[0]  # the finest value, not an extrapolation
        r = conv.spacings[1] / conv.spacings[0]
        assert conv.error_bar == pytest.approx(3.0 * conv.change / (r - 1.0))  # Fs = 3, p = 1
    assert wobble.error_bar == pytest.approx(0.18)  # 3 x 0.02 / (4/3 - 1): the wobble's own size, and more


def test_two_spacings_give_the_cautious_error_bar_and_one_gives_none():
    two = richardson([0.05, 0.1], [0.80, 0.75])
    assert not two.observed and two.estimate == 0.80
    assert two.error_bar == pytest.approx(3.0 * 0.05 / (2.0 - 1.0))
    one = richardson([0.05], [0.8])
    assert np.isnan(one.error_bar) and np.isnan(one.change) and one.estimate == 0.8
    with pytest.raises(ValueError, match="spacings must differ"):
        richardson([0.05, 0.05], [0.8, 0.81])


SCENE = """scene = "flume"
duration = 0.8
[part.{part}.scene]
depth = 0.2
length = 2.0
crest_x = 0.5
gauges = [0.7, 1.3]
epsilon = 0.3
"""
TRADE_SUITE = ("[suite]\nname = \"mini_trade\"\n"
               + "[part.ladder.study]\n" + SCENE.format(part="ladder")
               + "[part.ladder.grid]\nl0 = [0.025, 0.02, 0.0166666666667]\n"
               + "[part.courant.study]\n" + SCENE.format(part="courant")
               + "l0 = 0.02\n[part.courant.grid]\ncourant = [0.1, 0.3]\n")


def test_a_suite_ends_in_a_trade_report_of_error_against_cost(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mini_trade.toml").write_text(TRADE_SUITE)
    assert main(["study", "mini_trade.toml", "--jobs", "2"]) == 0
    folder = tmp_path / "reports" / "mini_trade"
    for name in ("trade.png", "trade.pdf", "trade.md", "trade.csv", "convergence.csv", "conservation.md"):
        assert (folder / name).stat().st_size > 300, name
    # the suite's conservation table has a row per case of every part (the shared C = 0.1 case in each)
    rows = [r for r in (folder / "conservation.md").read_text().splitlines()
            if r.startswith("| ") and "mini_trade-" in r]
    assert sorted(r.split(" | ")[1] for r in rows) == ["mini_trade-courant"] * 2 + ["mini_trade-ladder"] * 3
    trade = pd.read_csv(folder / "trade.csv")
    celerity = trade[trade.metric == "celerity / sqrt(g d)"]
    # the ladder's three spacings and the knob at C = 0.3 (C = 0.1 is the default: a ladder rung)
    assert sorted(celerity["d/l0"].round(1)) == [8.0, 10.0, 10.0, 12.0]
    assert list(celerity[celerity.knob != "ladder"].knob) == ["C 0.3"]
    exact = exact_froude(0.3)
    assert np.allclose(celerity.reference, exact)
    assert np.allclose(celerity.error, (celerity.value - exact) / exact)
    assert (celerity.error.abs() < 0.1).all()  # the crest travels within 10% of the exact celerity
    assert (celerity.core_s > 0).all() and (celerity.core_s_as_run > 0).all() and (celerity.us > 0).all()
    conv = pd.read_csv(folder / "convergence.csv")
    assert set(conv.metric) == {"celerity / sqrt(g d)", "crest ratio, last gauge / first"}
    assert (conv["d/l0"] == "12, 10, 8").all()
    # the same report is redrawn from the stored results alone, without the parts' own
    (folder / "trade.png").unlink()
    parts = [tmp_path / "reports" / f"mini_trade-{p}" for p in ("ladder", "courant")]
    for f in parts[0].glob("*"):
        f.unlink()
    assert main(["report", "mini_trade.toml", "--trade-only"]) == 0
    assert (folder / "trade.png").is_file() and not any(parts[0].iterdir())


CONVERGE_STUDY = """
[study]
name = "conv"
""" + SCENE.replace("[part.{part}.scene]", "[scene]") + "l0 = 0.025\n"


def test_a_curtain_flume_of_another_length_is_a_knob_not_a_rung_of_the_ladder():
    from types import SimpleNamespace

    from workbench.study import load_studies
    from workbench.trade import knobs, usual_length

    lee, = load_studies("resolution_tradeoff", parts=["curtain_lee"])
    one = [SimpleNamespace(case=k) for k in lee.cases if k.values["epsilon"] == 0.3 and k.values["immersion"] == 0.5]
    assert usual_length(one) == 10.0                              # a tie: the longest, the paper's 10 m
    labels = {c.case.values["length"]: knobs(c, usual_length(one)) for c in one}
    assert labels[10.0] == {} and labels[7.2] == {"length": 7.2}
    wall, = load_studies("resolution_tradeoff", parts=["wall_ladder"])
    walls = [SimpleNamespace(case=c) for c in wall.cases]           # sized by the scene: no length
    assert usual_length(walls) is None and all(knobs(c, None) == {} for c in walls)


def test_converge_refines_until_the_error_bar_is_within_the_tolerance(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "conv.toml").write_text(CONVERGE_STUDY)
    assert main(["converge", "conv.toml", "--metric", "pier", "--tolerance", "0.1"]) == 2
    assert "--metric pier: not a metric of a flume study; choose from celerity, crest" in capsys.readouterr().err
    # a loose tolerance: two rungs (d/8, the study's own, and d/11) settle it
    assert main(["converge", "conv.toml", "--metric", "celerity", "--tolerance", "0.5", "--jobs", "2"]) == 0
    out = capsys.readouterr().out
    assert "celerity" in out and "converged at d/11" in out
    ds = xr.open_dataset(tmp_path / "workspace" / "conv" / "convergence.nc")
    assert float(ds.celerity_finest_layers) == 11
    # the estimate's error bar covers the exact solitary wave's celerity
    assert abs(float(ds.celerity_estimate) - exact_froude(0.3)) <= float(ds.celerity_error_bar)
    summary = xr.open_dataset(tmp_path / "workspace" / "conv" / "summary.nc")
    assert float(summary.celerity_estimate) == float(ds.celerity_estimate)  # beside the metric
    ran = sorted(tmp_path.glob("workspace/conv-convergence/cases/*/result.nc"))
    assert len(ran) == 2
    # a tolerance no ladder this short meets: one more rung (d/15), only that one run, then it says so
    stamps = [p.stat().st_mtime for p in ran]
    assert main(["converge", "conv.toml", "--metric", "celerity", "--tolerance", "1e-6", "--finest", "16"]) == 1
    assert "NOT converged at d/15" in capsys.readouterr().out
    assert len(list(tmp_path.glob("workspace/conv-convergence/cases/*/result.nc"))) == 3
    assert [p.stat().st_mtime for p in ran] == stamps
    assert main(["status", "conv-convergence"]) == 0  # the ladder is a study of the workspace like any other
    assert capsys.readouterr().out.count("done") == 3
    assert main(["report", "conv.toml"]) == 0
    md = (tmp_path / "reports" / "conv" / "summary.md").read_text()
    assert "## Convergence (`workbench converge`, tolerance 1e-06)" in md and "| 15 |" in md


def test_an_early_flattening_cannot_shrink_the_error_bar_below_the_extrapolation():
    # the curtain's Kt at eps 0.6, d_immer/d 0.75 over d/8 ... d/20: a slow rise whose last step flattens
    conv = richardson([1 / 20, 1 / 16, 1 / 12, 1 / 8], [0.421, 0.417, 0.354, 0.295])
    assert conv.observed and conv.estimate > 0.5
    assert conv.error_bar >= 1.25 * abs(conv.estimate - conv.values[0])
