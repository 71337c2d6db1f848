"""tailmorph predict: skeleton → design, and the prediction campaign on a tiny grid."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tailmorph.campaign import CampaignSpec, Configuration, SpecMismatch, load, run_campaign
from tailmorph.cli import app
from tailmorph.model.config import BodyPlan, Limits
from tailmorph.predict.design import PredictError, animal_body_plan, group_vertebrae, skeletal_design
from tailmorph.targets import default_targets
from tailmorph.trajopt.problem import Grid, SolverOptions

# Coarse test grids: re-simulation gaps up to ~0.1 rad are accepted (machinery only, not results).
LOOSE = SolverOptions.flat(validation_tol=1.0, momentum_tol=1.0)

REPO = Path(__file__).resolve().parents[1]
SYNTHETIC = REPO / "data" / "specimens" / "synthetic_example_specimens.xlsx"


def test_grouping_equal_counts_larger_groups_proximal():
    # 10 vertebrae into 4 links: sizes 3, 3, 2, 2.
    assert group_vertebrae(10, 4) == [[1, 2, 3], [4, 5, 6], [7, 8], [9, 10]]
    assert group_vertebrae(3, 3) == [[1], [2], [3]]
    with pytest.raises(PredictError, match="more than the specimen's 3 vertebrae"):
        group_vertebrae(3, 4)


def test_lumped_lengths_are_group_sums_scaled_to_the_body():
    mm = [10.0, 20.0, 30.0, 40.0, 50.0, 50.0]  # total 200 mm
    sd = skeletal_design("X", mm, links=3)
    # Groups (Ca1-2, Ca3-4, Ca5-6) sum to 30, 70, 100 mm → ×1.5 m / 200 mm.
    assert sd.design.lengths == pytest.approx((0.225, 0.525, 0.75))
    assert sd.grouping_labels() == ["Ca1–Ca2", "Ca3–Ca4", "Ca5–Ca6"]
    assert sum(sd.design.link_masses) == pytest.approx(1.5)
    pv = skeletal_design("X", mm, per_vertebra=True)
    assert pv.n_links == 6 and pv.design.lengths[0] == pytest.approx(0.075)


def test_short_measured_links_are_kept_as_measured():
    # Limits.min_link_length (0.2 m) bounds optimised lengths only: a measured 5 mm bone of a 165 mm series
    # scaled to 1.5 m is 0.045 m, and the design keeps it (it used to be refused).
    mm = [5.0, 5.0, 50.0, 50.0, 50.0, 5.0]
    sd = skeletal_design("X", mm, links=6)
    assert sd.design.lengths == pytest.approx(tuple(1.5 * x / 165.0 for x in mm))
    assert min(sd.design.lengths) < Limits().min_link_length


def test_animal_body_plan_uses_measured_length():
    body = animal_body_plan([100.0, 200.0], body_mass=2.0, tail_mass=0.2, torso_box=(0.1, 0.3, 0.1))
    assert body.tail_length == pytest.approx(0.3)
    assert body.tail_box[0] == pytest.approx(0.02)
    with pytest.raises(PredictError, match="tail_mass"):
        animal_body_plan([100.0], body_mass=2.0, tail_mass=-1, torso_box=(0.1, 0.3, 0.1))


def test_store_can_be_extended_but_not_changed(tmp_path):
    base = dict(targets=tuple(default_targets([0])), starts=("zero",), grid=Grid(dt=0.05), solver=LOOSE)
    store = tmp_path / "s.sqlite"
    a = CampaignSpec(name="a", configurations=(Configuration.uniform(1),), **base)
    run_campaign(a, store, workers=1, progress=False)
    first = load(store)
    b = CampaignSpec(name="b", configurations=(Configuration.uniform(1), Configuration.explicit("specimen-x-k2", lengths=(1.0, 0.5))), **base)
    with pytest.raises(SpecMismatch):
        run_campaign(b, store, workers=1, progress=False)
    s = run_campaign(b, store, workers=1, progress=False, extend=True)
    assert s.skipped == 1 and s.ran == 1
    both = load(store)
    assert sorted(both.config) == ["specimen-x-k2", "uniform-1"]
    # The earlier result is untouched.
    assert both.loc[both.config == "uniform-1", "cost"].iloc[0] == first["cost"].iloc[0]
    # Changing a shared setting is still refused.
    c = CampaignSpec(name="c", configurations=(Configuration.uniform(1),), targets=base["targets"], starts=("line",), grid=base["grid"], solver=LOOSE)
    with pytest.raises(SpecMismatch, match="starts"):
        run_campaign(c, store, workers=1, progress=False, extend=True)


def test_a_store_grows_to_more_targets_and_solves_only_the_new_ones(tmp_path):
    """--targets 1 then --targets 2 in one store: the new target of every configuration is solved, the stored
    results stay as they were; a store is not shrunk or reordered (other targets first are refused)."""
    base = dict(starts=("zero",), grid=Grid(dt=0.05), solver=LOOSE, configurations=(Configuration.uniform(1),))
    store = tmp_path / "s.sqlite"
    one = CampaignSpec(name="p", targets=tuple(default_targets([0])), **base)
    run_campaign(one, store, workers=1, progress=False, extend=True)
    first = load(store)
    two = CampaignSpec(name="p", targets=tuple(default_targets([0, 1])), **base)
    with pytest.raises(SpecMismatch):  # without extend: refused as before
        run_campaign(two, store, workers=1, progress=False)
    s = run_campaign(two, store, workers=1, progress=False, extend=True)
    assert (s.total, s.skipped, s.ran) == (2, 1, 1)
    both = load(store)
    assert sorted(both.target) == [0, 1]
    assert both.loc[both.target == 0, "cost"].iloc[0] == first["cost"].iloc[0]
    other = CampaignSpec(name="p", targets=tuple(default_targets([1, 2])), **base)
    with pytest.raises(SpecMismatch, match="targets"):
        run_campaign(other, store, workers=1, progress=False, extend=True)
    # a store shared with another configuration grows only with all of them (none is left pending)
    shared = {**base, "configurations": (Configuration.uniform(1), Configuration.uniform(2))}
    run_campaign(CampaignSpec(name="p", targets=tuple(default_targets([0, 1])), **shared), store, workers=1,
                 progress=False, extend=True)
    with pytest.raises(SpecMismatch):
        run_campaign(CampaignSpec(name="p", targets=tuple(default_targets([0, 1, 2])), **base), store, workers=1,
                     progress=False, extend=True)


runner = CliRunner()


def test_predict_cli_unknown_specimen_lists_available():
    res = runner.invoke(app, ["predict", str(SYNTHETIC), "--specimen", "NOPE", "--links", "2"])
    assert res.exit_code != 0
    assert "available" in res.output and "SYN-001" in res.output


def test_predict_cli_needs_exactly_one_mode():
    res = runner.invoke(app, ["predict", str(SYNTHETIC), "--specimen", "SYN-001"])
    assert res.exit_code != 0 and "--per-vertebra" in res.output


def test_predict_cli_end_to_end_two_specimens_share_a_store(tmp_path):
    out = tmp_path / "pred"
    # No --starts: predict's own default is one zero start.
    args = ["predict", str(SYNTHETIC), "--links", "2", "--targets", "2", "--dt", "0.05", "--validation-tol", "1",
            "--momentum-tol", "1", "-o", str(out), "--workers", "1"]
    res = runner.invoke(app, [*args, "--specimen", "SYN-001"])
    assert res.exit_code == 0, res.output
    assert "SYNTHETIC" in res.output and "SYN-001" in res.output and "improv" in res.output
    # The estimate is printed before the solves: 2 configurations × 2 targets, one start each.
    assert res.output.index("estimate: 4 task(s) to solve × 1 start(s) each") < res.output.index("SYN-001 (2 links)")
    doc = json.loads((out / "prediction.json").read_text())
    assert doc["starts"] == ["zero"] and doc["targets"] == 2 and doc["estimate"]["tasks"] == 4
    p = doc["predictions"][0]
    assert p["converged"] == 2 and p["pairs"] == 2 and len(p["lengths"]) == 2 and len(p["grouping"]) == 2
    assert np.isfinite(p["improvement_pct_mean"]) and p["rank_in_store"] == 1
    assert len(p["vertebra_lengths_mm"]) >= 2 and p["mode"] == "links"  # the design's record (SkeletalDesign.to_dict)
    _check_answer_in_words(p, doc, out / "predict.sqlite", res.output)
    # The URDFs load in Pinocchio with the design's masses.
    import pinocchio as pin

    model = pin.buildModelFromXML(Path(p["urdf"]).read_text())
    assert model.nq == 3 + 2 * 2 and pin.computeTotalMass(model) == pytest.approx(6.5)
    assert (out / "predict.html").exists()
    # A second specimen into the same store: it is ranked among both.
    res = runner.invoke(app, [*args, "--specimen", "SYN-010", "--no-report"])
    assert res.exit_code == 0, res.output
    doc2 = json.loads((out / "prediction.json").read_text())
    assert doc2["predictions"][0]["specimens_in_store"] == 2
    assert {r["config"] for r in doc2["ranking"]} == {"specimen-SYN-001-k2", "specimen-SYN-010-k2"}
    p2 = doc2["predictions"][0]
    assert p2["in_words"]["rank"] == (f"rank {p2['rank_in_store']} of 2 specimens predicted in this store with the same "
                                      "grouping, link count and body (lumped 2, study body); 1 = the largest mean improvement")
    assert p2["in_words"]["rank"] in " ".join(res.output.split())


def _check_answer_in_words(p: dict, doc: dict, store: Path, output: str) -> None:
    """The prediction's numbers against the store's costs, and its sentences against those numbers."""
    from scipy import stats as sps

    from tailmorph.specimens import lengths_of, load_specimens

    results = load(store)
    a = results[results.config == p["config"]].set_index("target")["cost"]
    b = results[results.config == p["uniform_config"]].set_index("target")["cost"].reindex(a.index)
    imp = (100 * (b - a) / b).to_numpy()
    assert p["improvement_pct_mean"] == pytest.approx(imp.mean())
    # The 95 % t interval over the targets, computed here from its textbook formula.
    half = sps.t.ppf(0.975, len(imp) - 1) * imp.std(ddof=1) / np.sqrt(len(imp))
    assert p["improvement_pct_ci_low"] == pytest.approx(imp.mean() - half)
    assert p["improvement_pct_ci_high"] == pytest.approx(imp.mean() + half)
    word = "better" if imp.mean() > 0 else "worse"
    assert p["verdict"] == word
    words = p["in_words"]
    assert words["answer"].startswith(f"this tail tracks {abs(imp.mean()):.3g} % {word} than a uniform tail of the same "
                                      "length and mass with 2 equal links (95 % CI ")
    assert words["answer"].endswith("over 2 targets, t interval)")
    assert words["caution"].startswith("n = 2 pairs: a smoke test, not evidence")
    assert words["scaling"].startswith("scaled to the model's 1.5 m, 1.5 kg tail: only proportions kept")
    flat = " ".join(output.split())
    for sentence in (words["answer"], words["caution"], words["scaling"]):
        assert sentence in flat
    # Lengths as measured (mm: each link the sum of its vertebrae) and as modelled (m), one scale between them.
    mm = np.asarray(lengths_of(load_specimens(SYNTHETIC), "SYN-001"), dtype=float)
    half_n = (len(mm) + 1) // 2  # 2 links: the larger group proximal
    assert p["link_lengths_mm"] == pytest.approx([mm[:half_n].sum(), mm[half_n:].sum()])
    assert p["measured_total_mm"] == pytest.approx(mm.sum()) and p["model_scale"] == pytest.approx(1.5 / (mm.sum() / 1000))
    assert p["lengths"] == pytest.approx(np.asarray(p["link_lengths_mm"]) * p["model_scale"] / 1000)
    assert "lengths as measured [mm]" in output and "lengths as modelled [m]" in output
    assert doc["units"]["joint_effort"].startswith("N²·m²·s") and doc["units"]["cost_median"] == "rad²·s"
    assert "joint effort [N²·m²·s]" in output and "t interval" in doc["ci_method"]


def test_predict_cli_solver_file_reaches_the_store_and_flags_override(tmp_path):
    """--settings-file sets SolverOptions (here the monotone barrier and a raw IPOPT option, and the wall-time limit under
    its name before 2026-12-18, max_cpu_time); --max-wall-time overrides it."""
    import sqlite3

    solver_toml = tmp_path / "solver.toml"
    solver_toml.write_text('[solver]\nmu_strategy = "monotone"\nmax_cpu_time = 77.0\nvalidation_tol = 1.0\nmomentum_tol = 1.0\n[solver.extra]\nmu_init = 0.01\n')
    out = tmp_path / "pred"
    res = runner.invoke(app, ["predict", str(SYNTHETIC), "--specimen", "SYN-001", "--links", "1", "--targets", "1", "--dt", "0.05",
                              "--starts", "zero", "--settings-file", str(solver_toml), "--max-wall-time", "120", "-o", str(out),
                              "--workers", "1", "--no-report"])
    assert res.exit_code == 0, res.output
    with sqlite3.connect(out / "predict.sqlite") as con:
        (spec_json,) = con.execute("select value from meta where key = 'spec_json'").fetchone()
    solver = SolverOptions.from_dict(json.loads(spec_json)["solver"]).flat_dict()
    assert solver["mu_strategy"] == "monotone" and solver["extra"] == {"mu_init": 0.01}
    assert solver["max_wall_time"] == 120.0 and solver["validation_tol"] == 1.0


@pytest.mark.parametrize(
    "text, message",
    [("[solver]\nmu_strategy = 'sideways'\n", "mu_strategy"), ("[solver]\nnot_an_option = 1\n", "not_an_option"),
     ("mu_strategy = 'monotone'\n", "[solver]"), ("[solver\n", "solver.toml"), ("[solver]\nextra = 'x'\n", "solver.toml")],
    ids=["bad-value", "unknown-field", "no-table", "not-toml", "extra-not-a-table"],
)
def test_predict_cli_bad_solver_file_names_file_and_field(tmp_path, text, message):
    solver_toml = tmp_path / "solver.toml"
    solver_toml.write_text(text)
    res = runner.invoke(app, ["predict", str(SYNTHETIC), "--specimen", "SYN-001", "--links", "1", "--targets", "1",
                              "--settings-file", str(solver_toml), "-o", str(tmp_path / "out"), "--no-report"])
    assert res.exit_code != 0
    flat = " ".join(res.output.split())
    assert message in flat and "solver" in flat


def test_prediction_configurations_carry_their_grouping_as_labels():
    """What a prediction configuration is (specimen, grouping, body, uniform counterpart) is data, never parsed from its
    name; a store written before labels gets the same labels from its names (legacy_labels)."""
    from tailmorph.campaign import Configuration
    from tailmorph.predict.run import configurations, legacy_labels, peer_group
    from tailmorph.specimens import lengths_of, load_specimens

    sd = skeletal_design("SYN-001", lengths_of(load_specimens(SYNTHETIC), "SYN-001"), links=3)
    measured, uniform = configurations(sd, None)
    assert dict(measured.labels) == {"role": "specimen", "specimen": "SYN-001", "grouping": "lumped", "body": "study",
                                     "uniform": uniform.name}
    assert uniform.label("role") == "uniform" and peer_group(measured) == "lumped 3, study body"
    old = Configuration(measured.name, measured.design, False, "explicit")  # as a store before labels holds it
    assert legacy_labels(old).labels == measured.labels
    own = configurations(sd, "SYN-001")[0]
    assert legacy_labels(Configuration(own.name, own.design, False, "explicit")).labels == own.labels


@pytest.mark.slow
def test_per_vertebra_prediction_is_set_beside_the_same_series_lumped(tmp_path):
    """--per-vertebra on an 8-vertebra series (user CSV), 2 targets on the coarse grid: the per-vertebra prediction
    (smooth basis, tail kept clear of itself) and, in its own store, the same series lumped into 2 links exactly as
    --links 2 solves it; prediction.json's comparison is the paired % computed here from the two stores."""
    csv = tmp_path / "eight.csv"
    # a crescendo–decrescendo with a short distal half: lumped into 2 links it is 1.32 m + 0.18 m, the second under
    # the 0.2 m minimum for optimised lengths, which does not apply to measured ones (it used to decline the comparison)
    mm = [9.0, 11.0, 12.0, 12.5, 2.0, 2.0, 1.0, 1.0]
    csv.write_text("specimen,species,vertebra,length_mm\n" + "".join(f"E1,Genus e,Ca{i + 1},{x}\n" for i, x in enumerate(mm)))
    out = tmp_path / "pv"
    common = ["--targets", "2", "--dt", "0.05", "--validation-tol", "1", "--momentum-tol", "1", "--workers", "1", "--no-report"]
    res = runner.invoke(app, ["predict", str(csv), "--specimen", "E1", "--per-vertebra", "--compare-links", "2",
                              "-o", str(out), *common])
    assert res.exit_code == 0, res.output
    doc = json.loads((out / "prediction.json").read_text())
    assert doc["chain"]["basis"] == "smooth" and doc["predictions"][0]["n_links"] == 8
    store = out / "predict.sqlite"
    problem = json.loads(__import__("sqlite3").connect(store).execute("SELECT problem_json FROM tasks LIMIT 1").fetchone()[0])
    assert problem["collision"]["self_collision"] is True and problem["solver"]["ipopt"]["max_wall_time"] == 1800.0
    lumped = doc["lumped"]
    assert lumped["links"] == 2 and Path(lumped["store"]) == tmp_path / "pv" / "predict-links2.sqlite"
    assert "no comparison" not in res.output
    # the lumped prediction is the --links 2 one: the same problems, so the same stored costs
    alone = tmp_path / "k2"
    res2 = runner.invoke(app, ["predict", str(csv), "--specimen", "E1", "--links", "2", "-o", str(alone), *common])
    assert res2.exit_code == 0, res2.output
    a, b = load(lumped["store"]), load(alone / "predict.sqlite")
    assert a.set_index(["config", "target"])["cost"].to_dict() == b.set_index(["config", "target"])["cost"].to_dict()
    from tailmorph.campaign.store import Store

    with Store.open(lumped["store"]) as s1, Store.open(alone / "predict.sqlite") as s2:
        assert s1.meta()["spec_hash"] == s2.meta()["spec_hash"]  # the same campaign, not just the same costs
    # the comparison, recomputed from the two stores
    r = lumped["comparison"][0]
    pv = load(store).set_index(["config", "target"])["cost"]
    k2 = a.set_index(["config", "target"])["cost"]
    pct = [100 * (k2[(r["lumped_config"], t)] - pv[(r["per_vertebra_config"], t)]) / k2[(r["lumped_config"], t)]
           for t in r["targets"]]
    assert r["pairs"] == len(pct) == 2 and r["pct_mean"] == pytest.approx(np.mean(pct))
    assert lumped["in_words"][0] in " ".join(res.output.split()) and "lumped into 2 rigid links" in lumped["in_words"][0]
