"""Execute the report notebooks with papermill and export standalone HTML.

Notebooks are package data (``tailmorph/notebooks/``, found through
:mod:`importlib.resources`; see :func:`notebook_dir`), copied from the editable
sources in the repository's ``notebooks/`` by ``tools/sync_package_data.py``,
so reports run the same from an installed wheel as from a checkout. Each has a
papermill ``parameters`` cell; this module
injects ``store``, ``specimens``, ``out_dir`` and ``preset`` and writes, per
notebook, the executed ``<name>.ipynb`` and ``<name>.html`` into the output
folder, plus ``index.html`` linking them. A notebook that raises is reported
(and the index marks it failed); the other notebooks still run.
"""

from __future__ import annotations

import html
import time
from dataclasses import dataclass
from pathlib import Path

REPORT_NOTEBOOKS = ("targets", "uniform_links", "variable_lengths", "specimens")
TITLES = {
    "targets": "Target torso trajectories",
    "uniform_links": "Equal-length tails: effect of the number of links",
    "variable_lengths": "Optimised link lengths vs equal lengths",
    "specimens": "Specimens: caudal vertebral profiles",
    "predict": "Prediction from a skeletal series",
    "study": "The study's findings (one table per question)",
    "sensitivity": "Sensitivity of the findings to the unstated parameters",
}


def has_study_design(store) -> bool:
    """Whether ``store`` holds what the ``study`` report compares: ≥ 2 uniform link counts and a variable one."""
    from ..campaign import load

    df = load(store)
    return df.loc[df.lengths_mode == "uniform", "n_links"].nunique() >= 2 and (df.lengths_mode == "variable").any()


def notebook_dir() -> Path:
    """The packaged report notebooks, ``tailmorph/notebooks/`` (package data, via :mod:`importlib.resources`)."""
    from importlib import resources

    entry = resources.files("tailmorph").joinpath("notebooks")
    here = Path(str(entry))
    if isinstance(entry, Path) and here.is_dir() and any(here.glob("*.ipynb")):
        return here
    raise FileNotFoundError(
        f"report notebooks not found in {here}: tailmorph was installed without its package data "
        "(reinstall it; in a source checkout run 'python tools/sync_package_data.py')"
    )


def notebook_path(name: str) -> Path:
    """``<notebook_dir>/<name>.ipynb``; a missing one is an error listing the notebooks that exist."""
    path = notebook_dir() / f"{name}.ipynb"
    if not path.is_file():
        have = ", ".join(sorted(p.stem for p in notebook_dir().glob("*.ipynb")))
        raise FileNotFoundError(
            f"no report notebook {path}; packaged notebooks: {have}. A notebook added to notebooks/ is packaged "
            "by 'python tools/sync_package_data.py' (make test and make demo run it)"
        )
    return path


@dataclass(frozen=True)
class NotebookRun:
    name: str
    ok: bool
    seconds: float
    ipynb: Path
    html: Path | None
    error: str | None = None


def execute_notebook(name: str, parameters: dict, out_dir: Path, kernel: str = "python3", timeout: int = 1800) -> NotebookRun:
    """Run ``notebooks/<name>.ipynb`` with ``parameters``; write executed .ipynb and .html to ``out_dir``."""
    import nbformat
    import papermill as pm
    from nbconvert import HTMLExporter

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    src = notebook_path(name)
    dst = out_dir / f"{name}.ipynb"
    t0 = time.perf_counter()
    error = None
    try:
        pm.execute_notebook(
            str(src), str(dst), parameters=parameters, kernel_name=kernel, cwd=str(Path.cwd()),
            progress_bar=False, execution_timeout=timeout,
        )
    except pm.PapermillExecutionError as exc:
        error = f"{exc.ename}: {exc.evalue}"
    html_path = None
    if dst.exists():
        nb = nbformat.read(str(dst), as_version=4)
        body, _ = HTMLExporter(template_name="classic").from_notebook_node(nb)
        html_path = out_dir / f"{name}.html"
        html_path.write_text(body)
    return NotebookRun(name, error is None, time.perf_counter() - t0, dst, html_path, error)


def write_index(runs: list[NotebookRun], out_dir: Path, banner: str | None = None) -> Path:
    """``index.html`` linking every report, with its status and run time."""
    rows = []
    for r in runs:
        link = f'<a href="{html.escape(r.html.name)}">{html.escape(TITLES.get(r.name, r.name))}</a>' if r.html else html.escape(r.name)
        status = "ok" if r.ok else f'<span style="color:#b00">FAILED: {html.escape(r.error or "")}</span>'
        rows.append(f"<tr><td>{link}</td><td>{status}</td><td>{r.seconds:.1f} s</td>"
                    f'<td><a href="{html.escape(r.ipynb.name)}">notebook</a></td></tr>')
    banner_html = f'<p style="background:#fff3cd;padding:8px;border:1px solid #e0c060">{html.escape(banner)}</p>' if banner else ""
    doc = (
        "<!doctype html><html><head><meta charset='utf-8'><title>tailmorph reports</title>"
        "<style>body{font-family:sans-serif;max-width:900px;margin:2em auto}td{padding:4px 12px}</style></head><body>"
        f"<h1>tailmorph reports</h1>{banner_html}<table><tr><th>report</th><th>status</th><th>run time</th><th></th></tr>"
        + "".join(rows)
        + f"</table><p>Generated {time.strftime('%Y-%m-%d %H:%M:%S')} by <code>tailmorph report</code>.</p></body></html>"
    )
    path = Path(out_dir) / "index.html"
    path.write_text(doc)
    return path


def run_reports(store: Path, specimens: Path, out_dir: Path, preset: str = "quick", notebooks=REPORT_NOTEBOOKS,
                extra_parameters: dict | None = None, progress: bool = True) -> list[NotebookRun]:
    """Execute the report notebooks and write the index. Returns one :class:`NotebookRun` per notebook."""
    from tqdm.auto import tqdm

    out_dir = Path(out_dir)
    # ``specimens``: one file, or several (the specimens report shows them side by side).
    files = [Path(p) for p in specimens] if isinstance(specimens, (list, tuple)) else [Path(specimens)]
    params = {"store": str(store), "specimens": str(files[0]) if len(files) == 1 else [str(p) for p in files],
              "out_dir": str(out_dir), "preset": preset}
    params.update(extra_parameters or {})
    import papermill as pm

    runs = []
    for name in tqdm(list(notebooks), desc="reports", unit="notebook", disable=not progress):
        declared = pm.inspect_notebook(str(notebook_path(name)))
        runs.append(execute_notebook(name, {k: v for k, v in params.items() if k in declared}, out_dir))
    write_index(runs, out_dir, specimen_banner(files))
    return runs


def specimen_banner(files) -> str | None:
    """The index page's note on the specimen files: which are SYNTHETIC, by what their data say.

    The rule is :func:`tailmorph.specimens.is_synthetic` (the ``source`` column),
    the same the specimens report applies; a file's name says nothing. ``None``
    when no file is synthetic.
    """
    from ..specimens import file_is_synthetic

    files = [Path(p) for p in files]
    synthetic = [p.name for p in files if file_is_synthetic(p)]
    if not synthetic:
        return None
    others = [p.name for p in files if p.name not in synthetic]
    return (f"The specimen data in {', '.join(synthetic)} are SYNTHETIC, generated for illustration: they are not "
            "measurements." + (f" {', '.join(others)}: measured specimens (see each file's README sheet and "
                               "source column)." if others else ""))
