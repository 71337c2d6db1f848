"""Solver settings split by kind (README, "Solver options"): flat and nested tables, old stores and TOML, the shared CLI flags.

Real IPOPT and real SQLite stores; the old store is ``tests/data/store_f6e2f8f.sqlite``,
written by tailmorph at commit f6e2f8f (flat ``solver`` table with ``blas_threads`` and
``torque_regularisation``) from ``tests/data/store_f6e2f8f.toml``.
"""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tailmorph.campaign import CampaignSpec, load, load_spec, run_campaign
from tailmorph.campaign.spec import spec_from_toml_dict
from tailmorph.cli import app
from tailmorph.trajopt.blas import BLAS_THREADS_ENV, worker_blas_threads
from tailmorph.cli.settings_flags import NO_FLAG, SettingsFlags, flag_name
from tailmorph.trajopt.ipopt_check import check_ipopt_extra
from tailmorph.trajopt.option_tables import solver_from_table
from tailmorph.trajopt.options import (
    BARRIER_STARTS,
    FLAT_NAMES,
    AcceptanceOptions,
    IpoptOptions,
    SettingError,
    SolverOptions,
    TranscriptionOptions,
)
from tailmorph.trajopt.problem import Problem, default_problem

DATA = Path(__file__).parent / "data"
OLD = DATA / "store_f6e2f8f"

#: The flat solver table every store written before the split holds (defaults of the time).
OLD_FLAT = {"tol": 1e-06, "max_iter": 1000, "max_cpu_time": 600.0, "linear_solver": "mumps", "mu_strategy": "adaptive",
            "accept_acceptable": False, "expand": None, "obj_scaling": "auto", "obj_scaling_reference": 24.0,
            "blas_threads": 1, "transcription": "separated", "dynamics": "implicit", "validation_mode": "local",
            "validation_tol": 1e-3, "momentum_tol": 1e-3, "acceleration_scale": 1.0, "torque_regularisation": 0.0, "extra": {}}


def test_flat_names_build_the_groups():
    s = SolverOptions.flat(dynamics="explicit", max_wall_time=300, validation_tol=0.5, transcription="compressed",
                           extra={"mu_init": 1e-3})
    assert s.transcription == TranscriptionOptions(form="compressed", dynamics="explicit")
    assert s.ipopt == IpoptOptions(max_wall_time=300, extra=(("mu_init", 1e-3),))
    assert s.acceptance == AcceptanceOptions(validation_tol=0.5)
    assert SolverOptions.from_dict(s.to_dict()) == s == SolverOptions.from_dict(s.flat_dict())
    # extra entries are merged by with_, as configuration overrides merge them over the campaign's
    assert dict(s.with_(extra={"bound_push": 1e-6}).ipopt.extra) == {"mu_init": 1e-3, "bound_push": 1e-6}
    # barrier_start, collision_constraints and pivot_order were added after the split
    # max_cpu_time was renamed max_wall_time (the one name of IPOPT's wall-time limit, in TOML, Python and CLI)
    assert set(FLAT_NAMES) == ((set(OLD_FLAT) - {"blas_threads", "torque_regularisation", "max_cpu_time"})
                               | {"barrier_start", "collision_constraints", "max_wall_time", "pivot_order"})


def test_an_old_flat_table_reads_as_the_same_options_and_ipopt_dict():
    s = SolverOptions.from_dict(OLD_FLAT, stored=True)
    assert s == SolverOptions.flat(barrier_start="standard", dynamics="implicit")
    # the options CasADi gets are those of the flat class before the split (read off its ipopt_options())
    assert s.ipopt.options() == {"tol": 1e-6, "max_iter": 1000, "max_wall_time": 600.0, "linear_solver": "mumps",
                                 "mu_strategy": "adaptive", "obj_scaling_factor": 1.0, "print_level": 0, "sb": "yes"}
    with pytest.warns(UserWarning, match="blas_threads"):
        assert SolverOptions.from_dict({**OLD_FLAT, "blas_threads": 2}, stored=True) == s


def test_a_stored_nonzero_regulariser_moves_onto_the_problem():
    p = default_problem(1, 0)
    d = p.to_dict()
    d.pop("torque_regularisation")
    d["solver"] = {**OLD_FLAT, "torque_regularisation": 1e-4}
    assert Problem.from_dict(d).torque_regularisation == 1e-4
    assert Problem.from_dict(p.with_(torque_regularisation=2e-4).to_dict()).torque_regularisation == 2e-4

    spec = load_spec("tiny")
    old = spec.to_dict()
    old["solver"] = {**OLD_FLAT, "torque_regularisation": 1e-4}
    back = CampaignSpec.from_dict(old)
    assert back.torque_regularisation == 1e-4 and back.problem(back.tasks()[0]).torque_regularisation == 1e-4
    assert back.hash != spec.hash and CampaignSpec.from_dict(back.to_dict()) == back


def test_toml_reads_the_regulariser_from_objective_or_an_old_solver_table():
    doc = {"configurations": {"uniform": [1, 2], "overrides": {"uniform-2": {"solver": {"torque_regularisation": 3e-4}}}},
           "targets": {"ids": [0]}, "solver": {"torque_regularisation": 1e-4, "max_iter": 50}}
    spec = spec_from_toml_dict(doc)
    assert spec.torque_regularisation == 1e-4 and spec.solver.ipopt.max_iter == 50
    assert [spec.problem(t).torque_regularisation for t in spec.tasks()] == [1e-4, 3e-4]
    new = spec_from_toml_dict({**doc, "solver": {"max_iter": 50}, "objective": {"torque_regularisation": 1e-4}})
    assert new.hash == spec.hash


def test_blas_threads_are_a_worker_setting_outside_the_hash(monkeypatch):
    spec = load_spec("tiny")
    monkeypatch.setenv(BLAS_THREADS_ENV, "2")
    assert worker_blas_threads() == 2 and not hasattr(SolverOptions(), "blas_threads")
    assert load_spec("tiny").hash == spec.hash
    assert "blas_threads" not in json.dumps(spec.solve_dict())


def test_a_store_written_before_the_split_resumes_with_its_own_toml(tmp_path):
    """The stored spec (flat solver table) hashes differently; read back through CampaignSpec.from_dict it is the TOML's spec."""
    for suffix in (".sqlite", ".sqlite-wal", ".sqlite-shm"):
        if OLD.with_suffix(suffix).exists():
            shutil.copy(OLD.with_suffix(suffix), tmp_path / f"old{suffix}")
    path = tmp_path / "old.sqlite"
    # the store ran with IPOPT's own initial barrier and implicit dynamics, the defaults of the time;
    # the TOML read today gets today's defaults, so it names the old ones to describe the same solves
    today = load_spec(OLD.with_suffix(".toml"))
    assert (today.solver.ipopt.barrier_start, today.solver.transcription.dynamics) == ("warm", "momentum")
    spec = today.with_(solver=today.solver.with_(barrier_start="standard", dynamics="implicit"))
    con = sqlite3.connect(path)
    meta = dict(con.execute("SELECT key, value FROM meta"))
    con.close()
    stored = json.loads(meta["spec_json"])
    assert "blas_threads" in stored["solver"] and meta["spec_hash"] != spec.hash  # really an old store
    assert CampaignSpec.from_dict(stored).hash == spec.hash
    before = load(path)
    summary = run_campaign(spec, path, workers=1, progress=False)
    assert (summary.ran, summary.skipped, summary.pending) == (0, 2, 0)
    assert load(path).equals(before)
    with pytest.raises(Exception, match="Refusing to mix results"):  # a real difference is still refused
        run_campaign(spec.with_(solver=spec.solver.with_(validation_tol=0.5)), path, workers=1, progress=False)
    with pytest.raises(Exception, match="barrier_start"):  # ... and so are today's defaults, by name
        run_campaign(today, path, workers=1, progress=False)
    with pytest.raises(Exception, match="dynamics"):
        run_campaign(spec.with_(solver=spec.solver.with_(dynamics="momentum")), path, workers=1, progress=False)


def test_solve_and_predict_take_every_solver_flag():
    import typer.main

    commands = typer.main.get_command(app).commands
    for command in ("solve", "predict"):
        flags = {o for p in commands[command].params for o in p.opts}
        assert {flag_name(n) for n in set(FLAT_NAMES) - set(NO_FLAG)} | {"--settings-file", "--blas-threads"} <= flags, command
    assert "--blas-threads" in {o for p in commands["campaign"].commands["run"].params for o in p.opts}
    assert flag_name("max_wall_time") == "--max-wall-time"


def test_solve_flags_override_the_solver_file(tmp_path):
    """One real solve: the file sets the barrier strategy and a raw IPOPT option, a flag overrides its max_iter."""
    path = tmp_path / "solver.toml"
    path.write_text('[solver]\nmu_strategy = "monotone"\nmax_iter = 1\n[solver.extra]\nmu_init = 0.01\n')
    out_json = tmp_path / "sol.json"
    result = CliRunner().invoke(app, ["solve", "-n", "1", "--dt", "0.05", "--starts", "zero", "--settings-file", str(path),
                                      "--max-iter", "2", "--validation-tol", "1", "--momentum-tol", "1",
                                      "--json", str(out_json)])
    assert result.exit_code == 2, result.output  # two IPOPT iterations do not converge
    solver = SolverOptions.from_dict(json.loads(out_json.read_text())["problem"]["solver"])
    assert solver.ipopt.mu_strategy == "monotone" and solver.ipopt.max_iter == 2 and dict(solver.ipopt.extra) == {"mu_init": 0.01}
    bad = CliRunner().invoke(app, ["solve", "-n", "1", "--dynamics", "lagrangian"])
    assert bad.exit_code == 2 and "--dynamics" in bad.output
    # the compressed form with the default (momentum) dynamics: the flag given is blamed, not a solver file
    bad = CliRunner().invoke(app, ["solve", "-n", "1", "--transcription", "compressed"])
    flat = " ".join(bad.output.split())
    assert bad.exit_code == 2 and "Invalid value for --transcription" in flat and "--settings-file" not in flat
    assert "set dynamics = 'implicit' or 'explicit'" in flat


def test_the_warm_barrier_start_is_a_named_option_set_that_extra_overrides():
    warm = IpoptOptions(barrier_start="warm", extra={"mu_init": 1e-3})
    opts = warm.options()
    assert {k: opts[k] for k in BARRIER_STARTS["warm"] if k != "mu_init"} == {
        k: v for k, v in BARRIER_STARTS["warm"].items() if k != "mu_init"}
    assert opts["mu_init"] == 1e-3 and opts["warm_start_init_point"] == "yes"
    assert not set(BARRIER_STARTS["warm"]) & set(IpoptOptions(barrier_start="standard").options())
    with pytest.raises(ValueError, match="solver.barrier_start must be one of 'standard', 'warm'"):
        IpoptOptions(barrier_start="hot")


def test_the_warm_barrier_start_reaches_the_standard_optimum_on_one_link():
    """Real IPOPT, uniform 1 on a coarse grid: the two initial-point settings find the same optimum."""
    from tailmorph.trajopt.problem import Grid
    from tailmorph.trajopt.solve import solve

    costs = {}
    for start in BARRIER_STARTS:
        p = default_problem(1, 0, starts=("zero",), grid=Grid(dt=0.02, duration=0.5),
                            solver=SolverOptions.flat(barrier_start=start))
        sol = solve(p, validate_solution=False)
        assert sol.success, (start, sol.status)
        costs[start] = sol.cost
    assert costs["warm"] == pytest.approx(costs["standard"], rel=1e-6)


def test_a_stored_table_without_a_later_setting_reads_the_value_stores_used_then():
    from tailmorph.trajopt.options import ADDED_SETTINGS

    # a user's table without them takes today's defaults; a stored one, the values of the time
    fresh = SolverOptions.from_dict(OLD_FLAT)
    stored = SolverOptions.from_dict(OLD_FLAT, stored=True)
    then = {k: v for k, v in ADDED_SETTINGS.items() if k not in OLD_FLAT}  # OLD_FLAT names dynamics and validation_mode
    assert set(then) == {"barrier_start", "collision_constraints"}
    assert stored.flat_dict() == {**fresh.flat_dict(), **then}
    nested = SolverOptions().to_dict()
    for group in nested.values():
        for name in ADDED_SETTINGS:
            group.pop("form" if name == "transcription" else name, None)
    assert SolverOptions.from_dict(nested, stored=True).flat_dict() == {**SolverOptions().flat_dict(), **ADDED_SETTINGS}
    # a stored table that names them keeps its own values
    warm = SolverOptions.flat(barrier_start="warm", collision_constraints="lazy")
    assert SolverOptions.from_dict(warm.to_dict(), stored=True) == warm


def test_setting_errors_name_their_settings_and_the_cli_blames_the_given_one(tmp_path):
    """The CLI blames a flag from the settings the error names, not from its wording."""
    with pytest.raises(SettingError) as err:
        SolverOptions.flat(transcription="compressed")
    assert err.value.settings == ("dynamics", "transcription")
    with pytest.raises(SettingError) as err:
        SolverOptions.flat(max_iter=0)
    assert err.value.settings == ("max_iter",)
    # both given: the first named (dynamics) is blamed
    both = CliRunner().invoke(app, ["solve", "-n", "1", "--dynamics", "momentum", "--transcription", "compressed"])
    assert both.exit_code == 2 and "Invalid value for --dynamics" in " ".join(both.output.split())
    # the bad pair comes from the file, an unrelated flag is given: the file is blamed
    path = tmp_path / "solver.toml"
    path.write_text('[solver]\ntranscription = "compressed"\n')
    from_file = CliRunner().invoke(app, ["solve", "-n", "1", "--settings-file", str(path), "--max-iter", "5"])
    flat = " ".join(from_file.output.split())
    assert from_file.exit_code == 2 and "Invalid value for --settings-file" in flat and "--max-iter" not in flat
    # a flag that mends the file's setting: file and flags are checked together, so it is accepted
    mended = SettingsFlags({"dynamics": "implicit"}, path).resolve().solver
    assert (mended.transcription.form, mended.transcription.dynamics) == ("compressed", "implicit")


def test_a_raw_ipopt_option_casadi_rejects_is_a_located_setting_error(tmp_path):
    """CasADi would raise at NLP construction; user input is refused first, naming ``extra``."""
    with pytest.raises(SettingError, match="not_an_ipopt_option: no such IPOPT option") as err:
        check_ipopt_extra((("mu_init", 1e-3), ("not_an_ipopt_option", 1)))
    assert err.value.settings == ("extra",)
    with pytest.raises(SettingError, match="mu_init: type mismatch"):
        check_ipopt_extra((("mu_init", "not_a_number"),))
    with pytest.raises(SettingError, match="numbers or strings"):
        check_ipopt_extra((("mu_init", [1, 2]),))
    check_ipopt_extra((("mu_init", 1e-3), ("hsllib", "/nonexistent/libhsl.so")))  # names and types IPOPT takes
    # a stored table is read whatever CasADi takes today; a spec table is checked
    stored = SolverOptions.from_dict({"extra": {"not_an_ipopt_option": 1}}, stored=True)
    assert dict(stored.ipopt.extra) == {"not_an_ipopt_option": 1}
    with pytest.raises(SettingError, match="not_an_ipopt_option"):
        solver_from_table({"extra": {"not_an_ipopt_option": 1}})
    path = tmp_path / "solver.toml"
    path.write_text("[solver.extra]\nnot_an_ipopt_option = 1\n")
    bad = CliRunner().invoke(app, ["solve", "-n", "1", "--settings-file", str(path)])
    flat = " ".join(bad.output.split())
    assert bad.exit_code == 2 and "Invalid value for --settings-file" in flat and "not_an_ipopt_option" in flat


def test_pivot_order_auto_orders_a_length_border_with_qamd_and_leaves_mumps_choice_otherwise():
    from tailmorph.trajopt.options import PIVOT_ORDERS

    auto = IpoptOptions()
    assert auto.options(length_border=True)["mumps_pivot_order"] == PIVOT_ORDERS["qamd"]
    assert "mumps_pivot_order" not in auto.options()  # IPOPT's default: the options of every stored study solve
    assert IpoptOptions(pivot_order="metis").options(length_border=True)["mumps_pivot_order"] == PIVOT_ORDERS["metis"]
    assert "mumps_pivot_order" not in IpoptOptions(pivot_order="mumps").options(length_border=True)
    assert "mumps_pivot_order" not in IpoptOptions(linear_solver="ma27").options(length_border=True)
    assert SolverOptions.from_dict({"pivot_order": "qamd"}).ipopt.pivot_order == "qamd"
    with pytest.raises(SettingError, match="pivot_order"):
        IpoptOptions(pivot_order="nested")
    with pytest.raises(SettingError, match="linear_solver is 'ma27'"):  # an ordering of MUMPS asked of another solver
        IpoptOptions(linear_solver="ma27", pivot_order="qamd")


def test_the_nlp_of_variable_lengths_in_a_basis_gets_qamd_and_the_study_chains_do_not():
    from tailmorph.model.basis import ChainModel
    from tailmorph.trajopt.nlp import nlp_key
    from tailmorph.trajopt.options import PIVOT_ORDERS
    from tailmorph.trajopt.settings import ProblemSettings

    basis = ProblemSettings(chain=ChainModel("smooth", 2, "motors"))
    keys = {(var, b): dict(nlp_key(default_problem(4, 0, variable_lengths=var, settings=ProblemSettings() if not b else basis)).ipopt)
            for var in (False, True) for b in (False, True)}
    assert keys[(True, True)]["mumps_pivot_order"] == PIVOT_ORDERS["qamd"]
    assert all("mumps_pivot_order" not in keys[k] for k in ((False, False), (True, False), (False, True)))


def test_pivot_order_at_its_default_is_not_written_so_older_specs_keep_their_hash():
    from tailmorph.campaign import load_spec

    assert "pivot_order" not in SolverOptions().to_dict()["ipopt"]
    assert SolverOptions.from_dict(SolverOptions().to_dict()) == SolverOptions()
    qamd = SolverOptions.flat(pivot_order="qamd")
    assert qamd.to_dict()["ipopt"]["pivot_order"] == "qamd" and SolverOptions.from_dict(qamd.to_dict()) == qamd
    # The tiny preset's hash as the code before pivot_order computed it (02493e3, checked in a worktree of it).
    assert load_spec("tiny").hash.startswith("c683edcc2ee7")
    # extra wins over the setting (applied last)
    assert IpoptOptions(extra=(("mumps_pivot_order", 2),)).options(length_border=True)["mumps_pivot_order"] == 2


def test_an_nlp_in_a_joint_space_basis_is_not_expanded_unless_asked():
    from tailmorph.model.basis import ChainModel
    from tailmorph.trajopt.nlp import nlp_key
    from tailmorph.trajopt.options import TranscriptionOptions
    from tailmorph.trajopt.settings import ProblemSettings

    assert TranscriptionOptions().expands(10) and not TranscriptionOptions().expands(13)  # the full model: as before
    assert not TranscriptionOptions().expands(10, basis=True) and TranscriptionOptions(expand=True).expands(10, basis=True)
    smooth = ProblemSettings(chain=ChainModel("smooth", 3, "motors"))
    assert not nlp_key(default_problem(10, 0, settings=smooth)).expand
    assert nlp_key(default_problem(4, 0)).expand
