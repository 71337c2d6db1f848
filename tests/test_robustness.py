"""Clear errors instead of tracebacks, and URDF round trips (review findings)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tailmorph.campaign import load_spec
from tailmorph.campaign.spec import SpecError
from tailmorph.cli import app
from tailmorph.model.config import BodyPlan, DesignError, TailDesign
from tailmorph.model.urdf import design_from_urdf, design_to_urdf

runner = CliRunner()


def test_urdf_round_trip_recovers_the_design():
    design = TailDesign.from_proportions([3, 2, 1], body=BodyPlan(torso_mass=3.0, tail_mass=0.7))
    assert design_from_urdf(design_to_urdf(design)) == design


def test_urdf_with_non_uniform_density_is_refused():
    text = design_to_urdf(TailDesign.uniform(2)).replace('<mass value="0.75"/>', '<mass value="0.5"/>', 1)
    with pytest.raises(DesignError, match="not proportional"):
        design_from_urdf(text, source="t.urdf")
    with pytest.raises(DesignError, match="not valid XML"):
        design_from_urdf("<robot", source="t.urdf")


def test_campaign_spec_takes_urdf_designs(tmp_path):
    design = TailDesign.from_proportions([1, 2, 1])
    (tmp_path / "tail.urdf").write_text(design_to_urdf(design))
    spec = tmp_path / "s.toml"
    spec.write_text('[configurations]\n[[configurations.designs]]\nname = "from-urdf"\nurdf = "tail.urdf"\n[targets]\nids = [0]\n')
    loaded = load_spec(spec)
    assert loaded.configuration("from-urdf").design == design
    spec.write_text('[configurations]\n[[configurations.designs]]\nname = "x"\nurdf = "missing.urdf"\n[targets]\nids = [0]\n')
    with pytest.raises(SpecError, match="missing.urdf"):
        load_spec(spec)


@pytest.mark.parametrize("toml, fragment", [
    ('[solver]\nmax_iter = "many"\n', "max_iter"),
    ("[collision]\ntorso_spheres = 0\n", "torso_spheres"),
])
def test_bad_solver_or_collision_options_fail_when_the_spec_is_read(tmp_path, toml, fragment):
    spec = tmp_path / "s.toml"
    spec.write_text("[configurations]\nuniform = [1]\n[targets]\nids = [0]\n" + toml)
    with pytest.raises(SpecError, match=fragment):
        load_spec(spec)


@pytest.mark.parametrize("args, hint", [
    (["urdf", "--links", "2", "-o", "/nonexistent-dir/a.urdf"], "--output"),
    (["solve", "--links", "1", "--json", "/nonexistent-dir/x.json"], "--json"),
])
def test_missing_output_folder_is_a_clear_error(args, hint):
    res = runner.invoke(app, args)
    assert res.exit_code != 0 and hint in res.output and "does not exist" in res.output


def test_corrupt_or_foreign_store_is_refused(tmp_path):
    corrupt = tmp_path / "corrupt.sqlite"
    corrupt.write_bytes(b"this is not sqlite" * 100)
    res = runner.invoke(app, ["campaign", "run", "tiny", "--store", str(corrupt)])
    assert res.exit_code != 0 and "corrupt.sqlite" in res.output
    import sqlite3

    foreign = tmp_path / "foreign.sqlite"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE birds (name TEXT)")
    con.commit()
    con.close()
    res = runner.invoke(app, ["campaign", "run", "tiny", "--store", str(foreign)])
    assert res.exit_code != 0 and "not a tailmorph results store" in res.output
    con = sqlite3.connect(foreign)
    assert [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")] == ["birds"]
    con.close()


def test_a_compressed_snapshot_given_as_a_store_says_how_to_read_it():
    snapshot = Path(__file__).resolve().parents[1] / "benchmarks/runs/2026-12-24/vertebrae10_rows.sqlite.xz"
    res = runner.invoke(app, ["findings", "--store", str(snapshot)])
    flat = " ".join(res.output.split())
    assert res.exit_code == 2 and "xz-compressed snapshot: decompress it first (xz -dk" in flat and "vertebrae10_rows" in flat


def test_stats_refuse_to_pool_two_configurations():
    from tailmorph.stats import anova_by_links

    rows = []
    for cfg in ("uniform-2", "uniform-2-body-X"):
        for t in range(3):
            rows.append(dict(config=cfg, n_links=2, lengths_mode="uniform", target=t, success=True, status="Solve_Succeeded",
                             cost=0.01 * (t + 1), tip_speed_max=1.0, max_total_effort=50.0))
    with pytest.raises(ValueError, match="would pool them"):
        anova_by_links(pd.DataFrame(rows))


def test_load_with_pending_tasks(tmp_path):
    # A store whose tasks have not run yet (e.g. a campaign killed before any result).
    from tailmorph.campaign import Store, load

    spec = load_spec("tiny")
    Store.create_or_open(tmp_path / "p.sqlite", spec).close()
    df = load(tmp_path / "p.sqlite", include_pending=True)
    assert len(df) == spec.n_tasks and (df["status"] == "pending").all() and not df["success"].any()
    assert df["lengths"].map(len).tolist() == [c.n_links for c in spec.configurations for _ in spec.targets]
    assert len(load(tmp_path / "p.sqlite")) == 0
