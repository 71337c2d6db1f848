"""The prediction in a biologist's terms (words, CI, caution, scaling, rank), the time estimate and the cheap defaults.

No solves: the records are built by hand, the estimate from a spec.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps
from typer.testing import CliRunner

from tailmorph.cli import app
from tailmorph.predict.design import animal_body_plan, skeletal_design
from tailmorph.campaign.plan import MEASURED, MEASURED_BASIS
from tailmorph.predict.estimate import estimate_run, seconds_per_start

MEASURED_S_PER_START = {n: s for (mode, n), s in MEASURED.seconds_per_start.items() if mode == "uniform"}
from tailmorph.predict.run import DEFAULT_STARTS, DEFAULT_TARGETS, PredictionSettings, build_spec, default_settings
from tailmorph.predict.terminal import format_prediction
from tailmorph.predict.words import MIN_PAIRS, answer, caution, ci_phrase, improvement_ci, in_words, rank_phrase, verdict
from tailmorph.cli.settings_flags import SettingsFlags
from tailmorph.trajopt.problem import Grid
from tailmorph.trajopt.settings import START_KINDS


def _record(mean, lo, hi, pairs, n_links=4, **more):
    return {"improvement_pct_mean": mean, "improvement_pct_ci_low": lo, "improvement_pct_ci_high": hi,
            "improvement_pct_ci_level": 0.95, "pairs": pairs, "n_links": n_links, **more}


# ---------------------------------------------------------------- the numbers
def test_ci_is_the_t_interval_of_the_mean_improvement():
    x = np.array([1.0, 3.0, 8.0, -2.0])
    ci = improvement_ci(x)
    lo, hi = sps.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=x.std(ddof=1) / np.sqrt(len(x)))
    assert ci["improvement_pct_ci_low"] == pytest.approx(lo) and ci["improvement_pct_ci_high"] == pytest.approx(hi)
    assert ci["improvement_pct_pval"] == pytest.approx(sps.ttest_1samp(x, 0.0).pvalue)  # the test the interval inverts
    assert np.isnan(improvement_ci([2.0])["improvement_pct_ci_low"])  # one pair: no interval


# ---------------------------------------------------------------- the words
@pytest.mark.parametrize("mean, lo, hi, word, ci", [
    (4.2, 1.0, 7.4, "4.2 % better than", "95 % CI 1–7.4 % better"),
    (-4.2, -7.4, -1.0, "4.2 % worse than", "95 % CI 1–7.4 % worse"),
    (-0.9, -4.1, 2.3, "0.9 % worse than", "95 % CI from 4.1 % worse to 2.3 % better"),
    (0.0, -1.0, 1.0, "as well as", "95 % CI from 1 % worse to 1 % better"),
])
def test_the_sign_is_said_in_words(mean, lo, hi, word, ci):
    p = _record(mean, lo, hi, pairs=12)
    assert answer(p) == (f"this tail tracks {word} a uniform tail of the same length and mass with 4 equal links "
                         f"({ci} over 12 targets, t interval)")
    assert verdict(mean) == ("better" if mean > 0 else "worse" if mean < 0 else "same")


def test_no_pairs_and_no_interval_are_said_plainly():
    assert answer(_record(float("nan"), float("nan"), float("nan"), pairs=0)).startswith("no comparison: no target was solved")
    assert verdict(float("nan")) is None
    assert ci_phrase(_record(2.0, float("nan"), float("nan"), pairs=1)) == "no 95 % CI: it needs at least 2 paired targets"
    assert ci_phrase(_record(2.0, float("nan"), float("nan"), pairs=3)) == "no 95 % CI: the 3 improvements are all equal"


def test_caution_below_ten_pairs():
    assert caution({"pairs": 3}).startswith("n = 3 pairs: a smoke test, not evidence")
    assert caution({"pairs": MIN_PAIRS - 1}) is not None and caution({"pairs": MIN_PAIRS}) is None


def test_scaling_says_measured_and_modelled_lengths():
    mm = [10.0, 20.0, 30.0, 40.0]  # 100 mm
    study = skeletal_design("X", mm, links=2)
    rec = {**study.to_dict(), "n_links": 2}
    assert rec["link_lengths_mm"] == [30.0, 70.0] and rec["lengths"] == pytest.approx([0.45, 1.05])
    words = in_words({**_record(1.0, 0.5, 1.5, 12, 2), **rec}, "study")
    assert words["scaling"] == ("scaled to the model's 1.5 m, 1.5 kg tail: only proportions kept (measured 100 mm in all; "
                                "the model tail is 15 × the animal's)")
    own = skeletal_design("X", mm, links=2, body=animal_body_plan(mm, 0.3, 0.05, (0.05, 0.15, 0.05)))
    words = in_words({**_record(1.0, 0.5, 1.5, 12, 2), **own.to_dict(), "n_links": 2}, "own")
    assert words["scaling"] == ("the animal's own body plan: tail 0.1 m, 0.05 kg, torso 0.3 kg (measured 100 mm in all; "
                                "lengths as measured)")
    assert own.to_dict()["lengths"] == pytest.approx([0.03, 0.07])


def test_rank_is_explained():
    assert rank_phrase({"rank_in_store": 2, "specimens_in_store": 3, "peer_group": "lumped 4, study body"}) == (
        "rank 2 of 3 specimens predicted in this store with the same grouping, link count and body "
        "(lumped 4, study body); 1 = the largest mean improvement")
    assert rank_phrase({"rank_in_store": 1, "specimens_in_store": 1, "peer_group": "lumped 4, study body"}).startswith(
        "rank 1 of 1: the only specimen predicted in this store")
    assert rank_phrase({"rank_in_store": None, "specimens_in_store": 1, "peer_group": "g"}).startswith("not ranked")


def test_a_prediction_json_written_before_the_words_still_prints():
    old = {"synthetic": False, "predictions": [{
        "specimen": "A", "n_links": 2, "cost_median": 0.1, "cost_iqr": 0.01, "uniform_cost_median": 0.11,
        "uniform_cost_iqr": 0.01, "improvement_pct_mean": 9.0, "statistic": 2.0, "pval": 0.1, "tip_speed_median": 3.0,
        "rank_in_store": 1, "specimens_in_store": 1, "grouping": ["Ca1–Ca3", "Ca4–Ca6"], "lengths": [0.8, 0.7],
        "converged": 3, "targets": 3, "uniform_converged": 3, "pairs": 3, "joint_effort": [1.0, 2.0]}]}
    text = format_prediction(old)
    assert "lengths as modelled [m]: 0.800, 0.700" in text and "joint effort [N²·m²·s]" in text


# ---------------------------------------------------------------- the estimate
def _spec(n_vertebrae=8, links=2, targets=3, **settings):
    sd = skeletal_design("X", list(np.linspace(10, 3, n_vertebrae)), links=links,
                         per_vertebra=links is None)
    return build_spec([(sd, None)], PredictionSettings(targets=targets, **settings))


def test_estimate_is_tasks_times_starts_times_the_measured_median():
    spec = _spec(targets=3, grid=Grid())  # 2 configurations (specimen, uniform) of 2 links × 3 targets, one zero start
    est = estimate_run(spec, set(), workers=2)
    assert (est.tasks, est.stored, est.starts, est.scale) == (6, 0, 1, 1.0)
    assert est.serial_seconds == pytest.approx(6 * MEASURED_S_PER_START[2]) and est.seconds == pytest.approx(est.serial_seconds / 2)
    assert "3.5 s at n = 2" in est.text() and "2026-12-17" in est.text() and "rough rule" not in est.text()
    # Stored tasks are skipped; every start counts; another grid scales by 0.004/dt and says it is a rough rule.
    resumed = estimate_run(spec, {(spec.tasks()[0].config, spec.tasks()[0].target)}, workers=1)
    assert (resumed.tasks, resumed.stored) == (5, 1) and "(1 already stored, skipped)" in resumed.text()
    study = estimate_run(_spec(targets=3, grid=Grid(), starts=START_KINDS), set(), workers=1)
    assert study.serial_seconds == pytest.approx(6 * 6 * MEASURED_S_PER_START[2])
    coarse = estimate_run(_spec(targets=3, grid=Grid(dt=0.02)), set(), workers=None)
    assert coarse.serial_seconds == pytest.approx(6 * MEASURED_S_PER_START[2] * 0.2)
    assert "× 0.2 for dt = 0.02 s (0.004/dt, a rough rule)" in coarse.text() and "one core" in coarse.text()


def test_estimate_is_unknown_above_six_links_outside_the_measured_basis():
    est = estimate_run(_spec(n_vertebrae=7, links=None, grid=Grid()), set(), workers=2)  # one joint per vertebra, full model
    assert est.serial_seconds is None and est.unknown_links == (7,)
    assert "time unknown (no measured median above n = 6 links" in est.text()


def test_a_per_vertebra_estimate_uses_the_basis_medians_and_their_power_law():
    from tailmorph.predict.run import PER_VERTEBRA_CHAIN

    assert MEASURED_BASIS.chain == PER_VERTEBRA_CHAIN  # what was measured is what predict --per-vertebra solves
    t20, t30 = (MEASURED_BASIS.lookup("uniform", n)[0] for n in (20, 30))
    pv = default_settings(per_vertebra=True)
    assert estimate_run(_spec(n_vertebrae=7, links=None, settings=pv), set(), workers=1).unknown_links == (7,)
    measured = estimate_run(_spec(n_vertebrae=20, links=None, settings=pv), set(), workers=2)  # specimen + uniform
    assert measured.serial_seconds == pytest.approx(2 * 3 * t20)
    assert "73.2 s at n = 20" in measured.text() and "2026-12-24" in measured.text() and "power law" not in measured.text()
    between = estimate_run(_spec(n_vertebrae=22, links=None, settings=pv), set(), workers=1)
    assert t20 < between.per_start[22] < t30 and "power law" in between.text()
    coarse = estimate_run(_spec(n_vertebrae=20, links=None, settings=pv.with_(grid=Grid(dt=0.01))), set(), workers=1)
    assert coarse.serial_seconds == pytest.approx(2 * 3 * t20 * 0.4)  # the grid rule applies in the basis too
    # An independent check of the extrapolation: the vertebrae preset's uniform-10 store measured a median of
    # 24.5 s per start (2026-12-24, beside another run); the rule gives 20 s.
    assert 15 < seconds_per_start(10, PER_VERTEBRA_CHAIN) < 24.5
    assert seconds_per_start(9, PER_VERTEBRA_CHAIN) is None and seconds_per_start(41, PER_VERTEBRA_CHAIN) is None
    assert seconds_per_start(20) is None  # the full model at 20: not measured (it does not converge)
    from tailmorph.model.basis import ChainModel
    assert seconds_per_start(20, ChainModel("smooth", 2)) is None and seconds_per_start(20, ChainModel("smooth", 3, "synergy")) is None


def test_the_vertebrae_preset_is_unknown_because_of_its_optimised_lengths_and_says_so():
    from tailmorph.campaign import load_spec

    est = estimate_run(load_spec("vertebrae"), set(), workers=2)
    assert est.serial_seconds is None and est.unknown_optimised == (10, 20, 30)
    assert est.per_start == pytest.approx({20: 73.2, 30: 156.1, 10: seconds_per_start(10, MEASURED_BASIS.chain)})
    assert "optimised lengths in a joint-space basis (n = 10, 20, 30) are not timed here" in est.text()
    assert "'tailmorph campaign plan' times them by the campaign medians at n = 20 (42.6 min per start), n = 30 " in est.text()
    full = estimate_run(_spec(n_vertebrae=7, links=None, grid=Grid()), set(), workers=1)
    assert "no measured median above n = 6 links" in full.text() and "did not converge" in full.text()


# ---------------------------------------------------------------- the cheap default, stated
def test_predict_defaults_are_cheap_and_the_study_scale_is_one_flag_pair_away(tmp_path):
    assert (DEFAULT_TARGETS, DEFAULT_STARTS) == (10, ("zero",))
    assert PredictionSettings().targets == 10 and PredictionSettings().starts == ("zero",)
    base = default_settings()
    assert SettingsFlags().resolve(base=base).starts == ("zero",)
    assert SettingsFlags({"starts": "all"}).resolve(base=base).starts == START_KINDS
    toml = tmp_path / "settings.toml"
    toml.write_text('starts = "all"\n')
    assert SettingsFlags(settings_file=toml).resolve(base=base).starts == START_KINDS  # the file overrides the base
    help_text = " ".join(CliRunner().invoke(app, ["predict", "--help"], terminal_width=200).output.split())
    assert "Cheap by default: --targets 10 --starts zero" in help_text and "--targets 100 --starts all" in help_text
    assert "[default here: zero; the study's: all]" in help_text and "[default: 10]" in help_text
    solve_help = " ".join(CliRunner().invoke(app, ["solve", "--help"], terminal_width=200).output.split())
    assert "default here" not in solve_help  # solve keeps ProblemSettings' default


def test_paired_pct_is_positive_when_the_cost_is_lower_than_the_reference():
    from tailmorph.predict.words import paired_pct

    np.testing.assert_allclose(paired_pct([2.0, 4.0, 0.5], [1.0, 5.0, 0.5]), [50.0, -25.0, 0.0])


def test_a_measured_row_given_twice_is_refused():
    import dataclasses

    with pytest.raises(ValueError, match="given twice"):
        dataclasses.replace(MEASURED, rows=MEASURED.rows + MEASURED.rows[:1])
