"""tailmorph installs and runs anywhere (README, "Installing from a wheel").

* The packaged notebooks and specimen files are current copies of their
  editable sources (``tools/sync_package_data.py``), found through
  ``importlib.resources``.
* Version, licence and citation metadata agree.
* The end-to-end test builds the sdist and wheel (isolated build, as pip
  does), installs the wheel into a fresh virtual environment with pip (pip's
  cache may serve the dependencies; nothing is reused from this
  environment), and from an empty folder runs ``tailmorph specimens check`` on
  the packaged files, ``tailmorph findings --reference`` (the shipped reference
  table, or the error that none is shipped yet), ``tailmorph solve --links 1
  --target 0`` and ``tailmorph report --preset tiny``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import tailmorph
from tailmorph.cli import app
from tailmorph.specimens.examples import EXAMPLES, example_path

from _tools import load_tool

REPO = Path(__file__).resolve().parents[1]


sync_tool = load_tool("sync_package_data")


def test_packaged_copies_equal_their_sources():
    stale = sync_tool.plan()
    assert not stale, "packaged copies are stale; run: python tools/sync_package_data.py\n" + "\n".join(map(str, stale))
    notebooks = sorted(p.name for p in (REPO / "notebooks").glob("*.ipynb"))
    packaged = sorted(p.name for p in (REPO / "tailmorph" / "notebooks").glob("*.ipynb"))
    assert notebooks and packaged == notebooks


def test_sync_copies_every_new_file_and_removes_stale_copies(tmp_path):
    (tmp_path / "nb").mkdir()
    (tmp_path / "pkg" / "nb").mkdir(parents=True)
    (tmp_path / "nb" / "a.ipynb").write_text("A")
    (tmp_path / "nb" / "new.ipynb").write_text("NEW")
    (tmp_path / "nb" / "notes.txt").write_text("not matched by the pattern")
    (tmp_path / "pkg" / "nb" / "a.ipynb").write_text("old A")
    (tmp_path / "pkg" / "nb" / "gone.ipynb").write_text("source deleted")
    pairs = (("nb", "*.ipynb", "pkg/nb"),)
    planned = sync_tool.plan(tmp_path, pairs)
    assert sorted((a.kind, a.target.name) for a in planned) == [("copy", "a.ipynb"), ("copy", "new.ipynb"), ("remove", "gone.ipynb")]
    sync_tool.sync(tmp_path, pairs)
    assert sorted(p.name for p in (tmp_path / "pkg" / "nb").iterdir()) == ["a.ipynb", "new.ipynb"]
    assert (tmp_path / "pkg" / "nb" / "a.ipynb").read_text() == "A"
    assert sync_tool.plan(tmp_path, pairs) == []
    with pytest.raises(FileNotFoundError, match="no \\*.xlsx files in"):
        sync_tool.plan(tmp_path, (("nb", "*.xlsx", "pkg/x"),))


def test_shipped_files_are_package_data():
    package = Path(tailmorph.__file__).resolve().parent
    for name, e in EXAMPLES.items():
        path = example_path(name)
        assert path.is_file() and path.resolve().parent == package / "data" / "specimens" and path.name == e.filename
    with pytest.raises(KeyError, match="available: template, synthetic, real"):
        example_path("nope")
    from tailmorph.reports.runner import notebook_dir

    assert notebook_dir().resolve() == package / "notebooks"


def test_version_licence_and_citation_agree():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.strip() == f"tailmorph {tailmorph.__version__}"
    meta = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert meta["project"]["license"] == "BSD-3-Clause" and "version" in meta["project"]["dynamic"]
    assert meta["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "tailmorph.__version__"}
    assert "BSD 3-Clause License" in (REPO / "LICENSE").read_text()
    cff = yaml.safe_load((REPO / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == tailmorph.__version__ and cff["license"] == "BSD-3-Clause"
    study = cff["preferred-citation"]
    assert study["title"] == "Jointed tails enhance control of three-dimensional body rotation"
    assert [a["family-names"] for a in study["authors"]] == ["Fu", "Zhang", "Weber", "Cooper", "Vasudevan", "Moore"]
    assert any("2406.09700" in i["value"] for i in study["identifiers"])
    data = cff["references"][0]
    assert data["journal"] == "Journal of Mammalian Evolution" and (data["volume"], data["start"], data["end"]) == (29, 931, 946)


# --------------------------------------------------------------------------------------------------
# Build, install into a fresh venv, run from an empty folder.

#: Lines a setuptools build prints for deprecated or problematic configuration.
SETUPTOOLS_WARNING = re.compile(r"SetuptoolsDeprecationWarning|SetuptoolsWarning|BuildBackendWarning|"
                                r"_DeprecatedConfig|is deprecated|^\s*warning:", re.MULTILINE | re.IGNORECASE)


def _clean_env(venv: Path | None = None) -> dict:
    """This process's environment without anything that points at the development install."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "PYTHONDONTWRITEBYTECODE", "PYTHONSTARTUP")
           and not k.startswith(("JUPYTER", "IPYTHON", "PYTEST"))}
    env["MPLBACKEND"] = "Agg"
    if venv is not None:
        env["VIRTUAL_ENV"] = str(venv)
        env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return env


def _run(args, cwd, env, timeout=1200):
    t0 = time.perf_counter()
    res = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    res.seconds = time.perf_counter() - t0
    return res


def _ok(res):
    assert res.returncode == 0, f"{' '.join(res.args)} exited {res.returncode}\n{res.stdout[-4000:]}\n{res.stderr[-4000:]}"
    return res


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv, empty work folder, env, timings): the wheel built from this checkout, installed fresh."""
    root = tmp_path_factory.mktemp("wheel")
    dist, venv, work = root / "dist", root / "venv", root / "work"
    work.mkdir()
    env = _clean_env()
    timings = {}
    build = _ok(_run([sys.executable, "-m", "build", "--outdir", dist, REPO], cwd=root, env=env))
    timings["build"] = build.seconds
    warnings = [line for line in (build.stdout + build.stderr).splitlines() if SETUPTOOLS_WARNING.search(line)]
    assert not warnings, "setuptools warned while building:\n" + "\n".join(warnings)
    wheels = list(dist.glob("tailmorph-*.whl"))
    assert len(wheels) == 1 and len(list(dist.glob("tailmorph-*.tar.gz"))) == 1
    _ok(_run([sys.executable, "-m", "venv", venv], cwd=root, env=env))
    venv_env = _clean_env(venv)
    install = _ok(_run([venv / "bin" / "python", "-m", "pip", "install", "--no-compile", "--disable-pip-version-check",
                        wheels[0]], cwd=root, env=venv_env))
    timings["install"] = install.seconds
    return venv, work, venv_env, wheels[0], timings


@pytest.mark.slow
@pytest.mark.timeout(2400)
def test_wheel_contains_every_notebook_specimen_file_and_preset(installed):
    *_, wheel, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = ([f"tailmorph/notebooks/{p.name}" for p in (REPO / "notebooks").glob("*.ipynb")]
                + [f"tailmorph/data/specimens/{p.name}" for p in (REPO / "data" / "specimens").glob("*.xlsx")]
                + [f"tailmorph/presets/{p.relative_to(REPO / 'tailmorph' / 'presets')}"
                   for p in (REPO / "tailmorph" / "presets").rglob("*.toml")]
                + [f"tailmorph/data/reference/{p.name}" for p in (REPO / "tailmorph" / "data" / "reference").iterdir()
                   if p.suffix in (".parquet", ".json", ".md")]
                + ["tailmorph/data/targets_default.json", "tailmorph/data/reference/README.md"])
    missing = sorted(set(expected) - names)
    assert not missing, f"not in {wheel.name}: {missing}"
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    meta = zipfile.ZipFile(wheel).read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert f"Version: {tailmorph.__version__}" in meta and "License-Expression: BSD-3-Clause" in meta


@pytest.mark.slow
@pytest.mark.timeout(2400)
def test_installed_wheel_runs_from_an_empty_folder(installed):
    venv, work, env, _, timings = installed
    assert not any(work.iterdir())
    exe = venv / "bin" / "tailmorph"
    res = _ok(_run([exe, "--version"], work, env))
    assert res.stdout.strip() == f"tailmorph {tailmorph.__version__}"
    # The package and its data come from the venv, not from this checkout.
    where = _ok(_run([venv / "bin" / "python", "-c", "import tailmorph, sys; print(tailmorph.__file__); print(sys.prefix)"],
                     work, env)).stdout.split()
    assert Path(where[0]).resolve().is_relative_to(venv.resolve()) and not Path(where[0]).resolve().is_relative_to(REPO)
    listing = _ok(_run([exe, "specimens", "examples"], work, env)).stdout
    paths = {line.split()[0]: Path(line.split()[-1]) for line in listing.splitlines() if line and not line[0].isspace()}
    assert set(paths) == set(EXAMPLES)
    for p in paths.values():
        assert p.resolve().is_relative_to(venv.resolve()) and p.is_file()

    # The packaged blank template is found and read; being blank, it has no specimens, and the check says where.
    res = _run([exe, "specimens", "check", paths["template"]], work, env)
    assert res.returncode == 1, res.stdout + res.stderr
    assert f"{paths['template']}: FAILED" in res.stdout and "0 specimen(s)" in res.stdout
    assert "sheet 'long', row 1: the table has a header but no data rows" in res.stdout
    # The two examples check clean.
    for name in ("synthetic", "real"):
        res = _ok(_run([exe, "specimens", "check", paths[name]], work, env))
        assert f"{paths[name]}: OK — 0 error(s), 0 warning(s)" in res.stdout

    # The shipped reference table loads from the wheel (or, while none is shipped, the error says so).
    shipped = (REPO / "tailmorph" / "data" / "reference" / "study100.parquet").exists()
    ref = _run([exe, "findings", "--reference"], work, env)
    if shipped:
        _ok(ref)
        assert "Reference table `study100` (shipped in `tailmorph/data/reference/`)" in ref.stdout
    else:
        assert ref.returncode == 2 and "no reference table 'study100' is shipped" in ref.stderr, ref.stdout + ref.stderr

    solve = _ok(_run([exe, "solve", "--links", "1", "--target", "0"], work, env))
    assert "converged [Solve_Succeeded]" in solve.stdout
    timings["solve"] = solve.seconds

    report = _ok(_run([exe, "report", "--preset", "tiny", "--out", "reports", "--workers", "2"], work, env))
    timings["report"] = report.seconds
    out = work / "reports"
    index = (out / "index.html").read_text()
    assert "FAILED" not in report.stdout and "FAILED" not in index
    for nb in ("targets", "uniform_links", "variable_lengths", "specimens"):
        assert (out / f"{nb}.html").stat().st_size > 10_000, nb
    specimens_html = (out / "specimens.html").read_text()
    assert "SYNTHETIC DATA" in specimens_html and "REAL DATA (measured)" in specimens_html
    assert "Gillet et al. 2022" in specimens_html and "left out of the two-group comparison" in specimens_html
    # Only the report's outputs were written into the working folder.
    assert sorted(p.name for p in work.iterdir()) == ["reports"]
    print("wheel test timings [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items()))
