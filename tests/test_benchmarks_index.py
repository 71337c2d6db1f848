"""benchmarks/ layout: the paths the docs name exist, and the archive is indexed (issue 24).

* A path under ``benchmarks/`` named in README.md, docs/model.md or benchmarks/**/*.md exists:
  written from the repository root (``benchmarks/...``, anywhere in the text) or, inside
  benchmarks/**/*.md, relative in an inline code span (resolved against the file's folder, the
  repository root or ``benchmarks/``). Globs (``*``) must match a file.
* Every file under ``benchmarks/probes/`` and ``benchmarks/runs/`` is named in
  ``benchmarks/INDEX.md`` by its path relative to ``benchmarks/``, in backticks.
* ``benchmarks/`` itself holds only README.md, INDEX.md, the two archive folders and the scripts
  of today's tables, each named in the README's script table.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARCHIVE = ("probes", "runs")
TOP_DOCS = {"README.md", "INDEX.md"}

#: ``benchmarks/...`` written from the repository root (not part of a longer path).
FULL_PATH = re.compile(r"(?<![\w/.-])benchmarks/[\w.*/-]*")
#: An inline code span, possibly wrapped onto a second line.
CODE_SPAN = re.compile(r"`([^`\n]+(?:\n[^`\n]+)?)`")
FENCE = re.compile(r"^```.*?^```[^\n]*$", re.S | re.M)
PATH_LIKE = re.compile(r"^[\w.*-]+(?:/[\w.*-]+)*/?$")
#: Suffixes that make a word in a code span a file reference (others, e.g. ``options.ADDED_SETTINGS``, are not).
FILE_SUFFIXES = (".py", ".md", ".txt", ".csv", ".log", ".c", ".sqlite", ".toml", ".jsonl")


def _exists(base: Path, rel: str) -> bool:
    if any(ch in rel for ch in "*?["):
        return any(base.glob(rel))
    return (base / rel).exists()


def _docs(root: Path) -> list[Path]:
    return [p for p in (root / "README.md", root / "docs" / "model.md") if p.exists()] + sorted(
        (root / "benchmarks").rglob("*.md"))


def missing_paths(root: Path) -> list[str]:
    """``file: path`` for every named path under benchmarks/ that does not exist."""
    bench = root / "benchmarks"
    out = []
    for doc in _docs(root):
        text = doc.read_text(encoding="utf-8")
        name = doc.relative_to(root).as_posix()
        for m in FULL_PATH.finditer(text):
            path = m.group(0).rstrip(".,;:")
            if not _exists(root, path):
                out.append(f"{name}: {path}")
        if bench not in doc.parents:
            continue
        for m in CODE_SPAN.finditer(FENCE.sub("", text)):
            word = m.group(1).split()[0].rstrip(",;:)")
            if word.startswith("benchmarks/") or not PATH_LIKE.match(word):
                continue
            if word.startswith(".") and not word.startswith(".."):
                continue  # .venv/bin/python and the like
            if not (word.endswith(FILE_SUFFIXES) or word.endswith("/")):
                continue
            if not any(_exists(base, word) for base in (doc.parent, root, bench)):
                out.append(f"{name}: {word}")
    return out


def unindexed_files(root: Path) -> list[str]:
    """Files under benchmarks/probes and benchmarks/runs that benchmarks/INDEX.md does not name."""
    bench = root / "benchmarks"
    index = (bench / "INDEX.md").read_text(encoding="utf-8")
    out = []
    for folder in ARCHIVE:
        for path in sorted((bench / folder).rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                rel = path.relative_to(bench).as_posix()
                if f"`{rel}`" not in index:
                    out.append(rel)
    return out


def stray_top_level(root: Path) -> list[str]:
    """Entries of benchmarks/ that are not README/INDEX, an archive folder or a script the README's table names."""
    bench = root / "benchmarks"
    readme = (bench / "README.md").read_text(encoding="utf-8")
    out = []
    for path in sorted(bench.iterdir()):
        if path.name == "__pycache__" or path.name in TOP_DOCS or (path.is_dir() and path.name in ARCHIVE):
            continue
        if path.suffix == ".py" and path.is_file() and re.search(rf"^\| `{re.escape(path.name)}` \|", readme, re.M):
            continue
        out.append(path.name)
    return out


def test_named_benchmark_paths_exist():
    assert missing_paths(ROOT) == []


def test_every_archived_file_is_in_the_index():
    assert unindexed_files(ROOT) == []


def test_top_level_holds_only_todays_scripts():
    assert stray_top_level(ROOT) == []


def test_checks_catch_a_stale_path_an_unlisted_file_and_a_stray_script(tmp_path):
    bench = tmp_path / "benchmarks"
    (bench / "runs" / "2000-01-01").mkdir(parents=True)
    (bench / "probes" / "lever").mkdir(parents=True)
    (bench / "runs" / "2000-01-01" / "kept.txt").write_text("raw\n")
    (bench / "runs" / "2000-01-01" / "forgotten.txt").write_text("raw\n")
    (bench / "probes" / "lever" / "probe.py").write_text("")
    (bench / "probes" / "lever" / "notes.md").write_text(
        "Output: `../../runs/2000-01-01/kept.txt`, `old_output.csv`, `probe.py --flag`.\n")
    (bench / "today.py").write_text("")
    (bench / "old_probe.py").write_text("")
    (bench / "README.md").write_text("| script |\n|---|\n| `today.py` | a table |\n")
    (bench / "INDEX.md").write_text(
        "| `runs/2000-01-01/kept.txt` | `probes/lever/probe.py` | `probes/lever/notes.md` |\n")
    (tmp_path / "README.md").write_text(
        "See `benchmarks/today.py`, benchmarks/runs/2000-01-01/kept.txt and `benchmarks/gone.py`.\n")

    assert missing_paths(tmp_path) == ["README.md: benchmarks/gone.py",
                                       "benchmarks/probes/lever/notes.md: old_output.csv"]
    assert unindexed_files(tmp_path) == ["runs/2000-01-01/forgotten.txt"]
    assert stray_top_level(tmp_path) == ["old_probe.py"]
