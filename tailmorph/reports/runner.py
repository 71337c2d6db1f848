"""Execute the report notebooks with papermill and export standalone HTML.

Notebooks are package data (``tailmorph/notebooks/``, found through
:mod:`importlib.resources`; see :func:`notebook_dir`), copied from the editable
sources in the repository's ``notebooks/`` by ``tools/sync_package_data.py``,
so reports run the same from an installed wheel as from a checkout. Each has a
papermill ``parameters`` cell; this module
injects ``store``, ``specimens``, ``out_dir`` and ``preset`` and writes, per
notebook, the executed ``<name>.ipynb`` (with its code) and ``<name>.html`` (a
report page without code, :mod:`.pages`) into the output folder, plus
``index.html`` saying what the reports show. A notebook that raises is reported
(and the index marks it failed); the other notebooks still run.

The kernel papermill starts talks to it over local IPC sockets in a private
temporary folder (POSIX) or over TCP with CurveZMQ encryption provisioned by
jupyter_client (elsewhere), see :func:`kernel_config`: the ``Kernel is running
over TCP without encryption`` warning of ipykernel ≥ 7 is answered the way it
asks, not hidden. The kernel's own log (not the cells' output, which stays in
the notebook) is kept off the terminal: jupyter_client interrupts a kernel
before shutting it down, and a kernel caught inside a message handler then logs
``KeyboardInterrupt caught in kernel`` at ERROR level; a kernel that dies still
fails its notebook (nbclient's ``DeadKernelError``).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from contextlib import contextmanager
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
#: Command-line settings of the kernel process: its log stays off the report's terminal (see the module docstring).
KERNEL_ARGUMENTS = ("--IPKernelApp.log_level=CRITICAL",)
#: Reports whose numbers come from the campaign store (``store`` parameter); ``predict`` reads the
#: store named in its ``prediction`` file. Their pages carry the SMOKE TEST banner when due.
READS_STORE = ("uniform_links", "variable_lengths", "study")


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


@contextmanager
def kernel_config():
    """traitlets ``Config`` of the kernel manager papermill starts (nbclient passes it on), for one run.

    POSIX: ``KernelManager.transport = "ipc"`` with ``KernelManager.ip`` in a new
    private folder (mode 0700, removed afterwards): Unix sockets, no TCP port at all,
    nothing written to the working folder, and no clash between kernels. Elsewhere
    (no IPC transport): TCP with ``KernelManager.transport_encryption = "auto"``
    (jupyter_client ≥ 8.10 provisions CurveZMQ keys when pyzmq has CURVE and the
    kernelspec declares it). Both: the kernel started with :data:`KERNEL_ARGUMENTS`
    (``NotebookClient.extra_arguments``).
    """
    from traitlets.config import Config

    client = {"NotebookClient": {"extra_arguments": list(KERNEL_ARGUMENTS)}}
    if os.name != "posix":
        import zmq

        yield Config({**client, "KernelManager": {"transport_encryption": "auto"} if zmq.has("curve") else {}})
        return
    folder = tempfile.mkdtemp(prefix="tailmorph-kernel-")
    try:
        yield Config({**client, "KernelManager": {"transport": "ipc", "ip": os.path.join(folder, "kernel")}})
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@dataclass(frozen=True)
class NotebookRun:
    """One executed report: ``ipynb`` (with code) and ``html`` (the page, None if nothing was written); seconds wall."""

    name: str
    ok: bool
    seconds: float
    ipynb: Path
    html: Path | None
    error: str | None = None


def report_store(name: str, parameters: dict) -> Path | None:
    """The results store report ``name`` reads its numbers from (None: it reads none)."""
    if name in READS_STORE and parameters.get("store"):
        return Path(parameters["store"])
    if name == "predict" and parameters.get("prediction"):
        try:
            return Path(json.loads(Path(parameters["prediction"]).read_text())["store"])
        except (OSError, ValueError, KeyError, TypeError):
            return None  # the report fails on it and says why
    return None


def shown_parameters(src: Path, parameters: dict) -> dict:
    """Every parameter of the notebook at ``src`` with the value it ran with (given, else its default)."""
    import papermill as pm

    declared = pm.inspect_notebook(str(src))
    return {k: parameters.get(k, v.get("default")) for k, v in declared.items()}


def execute_notebook(name: str, parameters: dict, out_dir: Path, kernel: str = "python3", timeout: int = 1800,
                     index: bool = False) -> NotebookRun:
    """Run ``notebooks/<name>.ipynb`` with ``parameters``; write the executed .ipynb and its page .html to ``out_dir``.

    ``index``: the page links back to ``index.html`` (:func:`run_reports` writes it).
    """
    import nbformat
    import papermill as pm

    from . import pages
    from .context import store_facts

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    src = notebook_path(name)
    dst = out_dir / f"{name}.ipynb"
    t0 = time.perf_counter()
    error = None
    try:
        with kernel_config() as config:
            pm.execute_notebook(
                str(src), str(dst), parameters=parameters, kernel_name=kernel, cwd=str(Path.cwd()),
                progress_bar=False, execution_timeout=timeout, config=config,
            )
    except pm.PapermillExecutionError as exc:
        error = f"{exc.ename}: {exc.evalue}"
    html_path = None
    if dst.exists():
        store = report_store(name, parameters)
        facts = store_facts(store) if store is not None else {}
        nb = nbformat.read(str(dst), as_version=4)
        pages.insert_header(nb, pages.header_cell(name, shown_parameters(src, parameters), facts, index))
        nbformat.write(nb, str(dst))
        html_path = pages.export_html(nb, out_dir / f"{name}.html")
    return NotebookRun(name, error is None, time.perf_counter() - t0, dst, html_path, error)


def run_reports(store: Path, specimens: Path, out_dir: Path, preset: str = "quick", notebooks=REPORT_NOTEBOOKS,
                extra_parameters: dict | None = None, progress: bool = True) -> list[NotebookRun]:
    """Execute the report notebooks and write the index. Returns one :class:`NotebookRun` per notebook."""
    from tqdm.auto import tqdm

    from . import pages
    from .context import specimen_kind, store_facts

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
        runs.append(execute_notebook(name, {k: v for k, v in params.items() if k in declared}, out_dir, index=True))
    prediction = None
    if params.get("prediction") and "predict" in notebooks:
        pred_store = report_store("predict", params)
        prediction = (Path(params["prediction"]), store_facts(pred_store) if pred_store else None)
    extra = {"sensitivity studies": params["sens_dir"]} if params.get("sens_dir") and "sensitivity" in notebooks else None
    pages.write_index(runs, out_dir, titles=TITLES, preset=preset, store_facts=store_facts(store),
                      specimen_kinds=[(p, specimen_kind(p)) for p in files], prediction=prediction, extra=extra,
                      note=specimen_banner(files))
    return runs


def specimen_banner(files) -> str | None:
    """The index page's note on the specimen files that are not documented measurements (None: all are REAL).

    The kinds are :func:`tailmorph.reports.context.specimen_kind`'s: SYNTHETIC by
    what the data say (the ``source`` column, the same rule as the specimens
    report); REAL only where the file documents its source; a file's name says
    nothing.
    """
    from .context import REAL, SYNTHETIC, specimen_kind

    files = [Path(p) for p in files]
    kinds = {p.name: specimen_kind(p) for p in files}
    synthetic = [n for n, k in kinds.items() if k == SYNTHETIC]
    user = [n for n, k in kinds.items() if k not in (SYNTHETIC, REAL)]
    real = [n for n, k in kinds.items() if k == REAL]
    if not synthetic and not user:
        return None
    parts = []
    if synthetic:
        parts.append(f"The specimen data in {', '.join(synthetic)} are SYNTHETIC, generated for illustration: they "
                     "are not measurements.")
    if user:
        parts.append(f"{', '.join(user)}: USER DATA, the source of the measurements is not stated in the file "
                     "(no README sheet with a source).")
    if real:
        parts.append(f"{', '.join(real)}: measured specimens (see each file's README sheet and source column).")
    return " ".join(parts)
