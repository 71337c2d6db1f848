"""`tailmorph campaign plan`: projected wall time from measured medians or a store's own timings, workers in memory."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tailmorph.campaign.load import load, load_provenance
from tailmorph.campaign import run_campaign
from tailmorph.campaign.plan import MEASURED, plan_campaign
from tailmorph.campaign.spec import CampaignSpec, Configuration, load_spec
from tailmorph.campaign.store import Store
from tailmorph.cli import app

REPO = Path(__file__).resolve().parents[1]


def test_the_measured_table_is_the_medians_of_its_raw_rows():
    # The one table of medians against the benchmark rows it cites (benchmarks/README.md, seventh session).
    folder = REPO / "benchmarks" / "runs" / MEASURED.date / "session7"
    assert f"runs/{MEASURED.date}/session7/momentum_uniform.csv" in MEASURED.source
    raw = pd.concat([pd.read_csv(folder / f"momentum_{m}.csv") for m in ("uniform", "variable")])
    for mode, n, per_start, build in MEASURED.rows:
        rows = raw[(raw.lengths_mode == mode) & (raw.n_links == n)]
        assert len(rows) == 10
        assert per_start == pytest.approx(rows.seconds.median(), abs=0.006)
        assert build == pytest.approx(rows.build_seconds.max(), abs=0.06)


def test_the_basis_table_of_optimised_lengths_is_the_medians_of_the_shipped_vertebrae_stores(tmp_path):
    import lzma
    import shutil

    from tailmorph.campaign import load_combined
    from tailmorph.campaign.plan import MEASURED_BASIS

    names = ("vertebrae20_30_results.sqlite.xz", "vertebrae30_results.sqlite.xz")
    assert all(name in MEASURED_BASIS.source for name in names)
    paths = []
    for name in names:
        out = tmp_path / name.removesuffix(".xz")
        with lzma.open(REPO / "benchmarks" / "runs" / "2026-12-24" / name) as src, open(out, "wb") as dst:
            shutil.copyfileobj(src, dst)
        paths.append(out)
    results = load_combined(paths).results
    rows = [r for r in MEASURED_BASIS.rows if r[0] == "variable"]
    assert [n for _, n, _, _ in rows] == [20, 30]
    for mode, n, per_start, build in rows:
        kept = results[(results.lengths_mode == mode) & (results.n_links == n) & results.success]
        assert len(kept) >= 3
        assert per_start == pytest.approx(kept.solve_seconds.median(), abs=0.06)
        assert build == pytest.approx(kept.build_seconds.max(), abs=0.06)


def test_a_plan_from_the_medians_is_their_sum_over_the_tasks():
    spec = load_spec("study100")
    one, two = plan_campaign(spec, 1), plan_campaign(spec, 2)
    per_task = {(m, n): s for m, n, s, _ in MEASURED.rows}
    builds = {(m, n): b for m, n, _, b in MEASURED.rows}
    keys = [(c.lengths_mode, c.n_links) for c in spec.configurations]
    core = sum(100 * per_task[k] for k in keys) / 3600  # one zero start per task
    assert one.core_hours == pytest.approx(core) and two.core_hours == pytest.approx(core)
    assert one.wall_hours == pytest.approx(core + sum(builds[k] for k in keys) / 3600)  # one worker builds each NLP once
    assert core / 2 < two.wall_hours < one.wall_hours
    assert (two.table["to_run"] == 100).all() and two.table["source"].str.startswith("measured 2026-12-17").all()
    assert two.peak_memory_mb is None and two.workers == 2 and "lower bound" in str(two)
    wide = plan_campaign(spec, 10_000)
    assert wide.wall_hours == pytest.approx((52.01 + 65.0) / 3600)  # the longest task and its build


def test_other_conditions_are_named_and_explicit_designs_time_as_uniform():
    tiny = plan_campaign("tiny", 2)
    assert tiny.table["source"].str.contains("grid dt 0.02 s").all()
    base = load_spec("tiny")
    spec = CampaignSpec("x", (Configuration.explicit("mine-3", lengths=(0.6, 0.5, 0.4)), Configuration.uniform(8)),
                        base.targets, settings=base.settings)
    p = plan_campaign(spec, 1).table.set_index("config")
    assert p.loc["mine-3", "seconds_per_start"] == MEASURED.lookup("uniform", 3)[0]
    assert "as uniform-3" in p.loc["mine-3", "source"] and p.loc["uniform-8", "source"] == "no measurement"
    with pytest.raises(ValueError, match="cores must be an integer >= 1"):
        plan_campaign("tiny", 0)


@pytest.mark.slow
def test_a_store_times_its_configurations_and_counts_workers_in_memory(tmp_path):
    done = tmp_path / "tiny.sqlite"
    run_campaign("tiny", done, workers=1, progress=False)
    spec = load_spec("tiny")
    partial = tmp_path / "partial.sqlite"
    with Store.open(done) as s, Store.create_or_open(partial, spec) as p:
        frame = load(s).merge(load_provenance(s), on=["config", "target"])
        for task in spec.tasks()[:3]:
            p.write_result(s.record(task.config, task.target))
    full = plan_campaign(spec, 2, memory_gb=4, store=done)
    rows = frame.set_index("config")
    for c in spec.configurations:
        r = rows.loc[[c.name]]
        assert full.table.set_index("config").loc[c.name, "seconds_per_start"] == pytest.approx(
            (r.wall_seconds / r.n_starts).median())
    peak = frame["peak_memory_mb"].max()
    assert full.peak_memory_mb == pytest.approx(peak) and full.workers_fit == math.floor(4 * 1024 / peak)
    assert full.core_hours == 0 and (full.table["to_run"] == 0).all()
    part = plan_campaign(spec, 2, store=partial)
    assert list(part.table["to_run"]) == [0, 1, 2]  # uniform-1 stored, uniform-2 half, variable-2 not at all
    assert part.table.set_index("config").loc["variable-2", "source"].startswith("measured")
    assert str(part).splitlines()[0] == f"plan for campaign 'tiny': 6 tasks, 3 to run (store {partial}), on 2 core(s)"
    tight = plan_campaign(spec, 2, memory_gb=0.5 * peak / 1024, store=done)
    assert tight.workers_fit == 0 and tight.workers == 1 and "exceeds" in str(tight)

    res = CliRunner().invoke(app, ["campaign", "plan", "tiny", "--cores", "2", "--memory", "4", "--store", str(done)])
    assert res.exit_code == 0, res.output
    assert "projected wall time" in res.output and f"worker(s) fit in 4 GB" in res.output


def test_plan_cli_names_the_bad_option():
    res = CliRunner().invoke(app, ["campaign", "plan", "study100", "--cores", "2", "--memory", "16"])
    assert res.exit_code == 0 and "plan for campaign 'study100': 1000 tasks, 1000 to run" in res.output
    bad = CliRunner().invoke(app, ["campaign", "plan", "study100", "--cores", "0"])
    assert bad.exit_code != 0 and "--cores" in bad.output
    bad = CliRunner().invoke(app, ["campaign", "plan", "study100", "--cores", "1", "--memory", "-1"])
    assert bad.exit_code != 0 and "--memory" in bad.output
    bad = CliRunner().invoke(app, ["campaign", "plan", "study100", "--cores", "1", "--store", "nope.sqlite"])
    assert bad.exit_code != 0 and "nope.sqlite not found" in bad.output
    bad = CliRunner().invoke(app, ["campaign", "plan", "no-such-preset", "--cores", "1"])
    assert bad.exit_code != 0 and "SPEC" in bad.output
