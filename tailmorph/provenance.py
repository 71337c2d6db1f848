"""Which code solved a result: the package version and a fingerprint of the solver sources.

Every stored result carries :func:`code_provenance` of the worker that solved it
(a worker may run other code than the client: another machine of a cluster, or
an older checkout), so a campaign resumed under changed code is never silently
mixed (``tailmorph campaign status`` shows the mix; ``campaign run`` warns and,
with ``--strict``, refuses).

The fingerprint is a SHA-256 over the files that decide a solve's answer
(:data:`SOLVER_SOURCES`: model, dynamics, transcription, trajectory
optimisation, targets and their default data), so two workers with the same
fingerprint solve identically whatever their install path, and an edit to a
report or the CLI does not change it. The git commit is added where the
package is imported from a git checkout (``+dirty`` when the solver sources
differ from it); an installed wheel has none.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
from pathlib import Path

#: Package-relative folders and files whose content decides a solve's answer.
SOLVER_SOURCES = ("model", "dynamics", "transcription", "trajopt", "targets.py", "schema.py", "data/targets_default.json")

PACKAGE_DIR = Path(__file__).resolve().parent


def _solver_files() -> list[Path]:
    files: list[Path] = []
    for name in SOLVER_SOURCES:
        p = PACKAGE_DIR / name
        if p.is_dir():
            files.extend(sorted(f for f in p.rglob("*.py") if "__pycache__" not in f.parts))
        elif p.exists():
            files.append(p)
    return files


def sources_fingerprint() -> str:
    """First 16 hex digits of the SHA-256 over :data:`SOLVER_SOURCES` (relative path and bytes of each file)."""
    h = hashlib.sha256()
    for f in _solver_files():
        h.update(f.relative_to(PACKAGE_DIR).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(PACKAGE_DIR), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_commit() -> str | None:
    """Short commit of the checkout the package is imported from (``+dirty`` if its solver sources
    have uncommitted changes), or None outside a git checkout of tailmorph."""
    top = _git("rev-parse", "--show-toplevel")
    if not top or not (Path(top) / "tailmorph" / "provenance.py").resolve() == Path(__file__).resolve():
        return None
    commit = _git("rev-parse", "--short=12", "HEAD")
    if commit is None:
        return None
    dirty = _git("status", "--porcelain", "--", *[str(PACKAGE_DIR / s) for s in SOLVER_SOURCES])
    return commit + ("+dirty" if dirty else "")


@functools.lru_cache(maxsize=1)
def code_provenance() -> dict:
    """``{"version", "commit", "sources"}`` of this process's tailmorph (computed once per process).

    ``version``: the package version; ``commit``: :func:`git_commit` (None for an
    installed wheel); ``sources``: :func:`sources_fingerprint`.
    """
    from . import __version__

    return {"version": str(__version__), "commit": git_commit(), "sources": sources_fingerprint()}


def describe(code: dict | None) -> str:
    """One line for a provenance dict: ``"tailmorph 0.1.0, commit 2cb21ac…, sources 1a2b…"`` (``"unrecorded"`` for None)."""
    if not code:
        return "unrecorded (stored before provenance was recorded)"
    commit = code.get("commit") or "no git commit"
    return f"tailmorph {code.get('version')}, {'commit ' + commit if code.get('commit') else commit}, sources {code.get('sources')}"


def same_code(a: dict | None, b: dict | None) -> bool:
    """Both provenance dicts name the same version and solver sources (the commit may differ: an edit
    outside :data:`SOLVER_SOURCES` does not change an answer)."""
    return bool(a) and bool(b) and (a.get("version"), a.get("sources")) == (b.get("version"), b.get("sources"))


class MixedCodeError(RuntimeError):
    """A resumed campaign would add results of other code to a store (``strict`` runs only)."""


def mixed_code_message(mix: list[tuple[dict | None, int]], current: dict) -> str | None:
    """What :func:`~tailmorph.campaign.runner.run_campaign` says when a store's results came from other code
    than ``current`` (None when every stored result came from the same code)."""
    other = [(c, n) for c, n in mix if not same_code(c, current)]
    if not other:
        return None
    lines = [f"{n} stored result(s) were solved by {describe(c)}" for c, n in other]
    return ("this store holds results of other code than this run's (" + describe(current) + "):\n  - "
            + "\n  - ".join(lines) + "\nresuming mixes them; every result keeps its own provenance "
            "(`tailmorph campaign status` shows the mix)")
