"""The HTML pages of the reports: one per executed notebook, and ``index.html``.

A report page is nbconvert's ``lab`` template with the code hidden (``exclude_input``
and the prompts; the executed ``.ipynb`` next to it keeps the code), no script
loaded from the network (require.js, MathJax and Mermaid are left out: the reports
use no LaTeX), and :data:`CSS`: a wide table scrolls inside its own box and an
image never runs past the page. Under the notebook's title, :func:`header_cell`
adds what the page shows: the parameters once, as a small table, the store's
preset and code, and the SMOKE TEST banner where
:func:`~tailmorph.reports.context.smoke_test_reasons` gives reasons.

The index says which data (store, specimen files with their kind, prediction),
preset, date and tailmorph version it shows, and has one paragraph per report:
the notebook's introduction and its headline, the output of the cell tagged
``headline`` (:data:`HEADLINE_TAG`).
"""

from __future__ import annotations

import html
import time
from pathlib import Path

#: Cells with this tag print a report's headline; the index quotes their output.
HEADLINE_TAG = "headline"
#: The tag of the cell :func:`header_cell` adds to an executed notebook.
HEADER_TAG = "tailmorph-header"

CSS = """
body.jp-Notebook { max-width: 1180px; margin: 0 auto; padding: 0 16px 48px; box-sizing: border-box; }
/* a wide table scrolls inside its own box instead of running past the page */
.jp-OutputArea-output, .jp-RenderedHTMLCommon, .jp-MarkdownOutput { overflow-x: auto; max-width: 100%; }
body.jp-Notebook .jp-RenderedHTMLCommon table { margin-left: 0; margin-right: auto; }
.jp-OutputArea-output img, .jp-RenderedImage img { max-width: 100%; height: auto; }
.tm-header { border: 1px solid #ccc; background: #fafafa; padding: 8px 12px; margin: 8px 0 16px; font-size: 0.92em; }
.tm-header table { border-collapse: collapse; margin: 4px 0; }
.tm-header td, .tm-header th { padding: 2px 10px 2px 0; text-align: left; vertical-align: top; border: none; }
.tm-header code { word-break: break-all; }
"""

TEMPLATE = (
    "{%- extends 'index.html.j2' -%}\n"
    "{%- block html_head_js -%}{%- endblock html_head_js -%}\n"
    "{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}\n"
    "{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}\n"
    "{% block extra_css %}<style type='text/css'>" + CSS + "</style>{% endblock extra_css %}\n"
)


def export_html(nb, path: Path) -> Path:
    """Write ``nb`` (an executed notebook node) as a standalone report page without code to ``path``."""
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab", extra_loaders=[DictLoader({"tailmorph_report.html.j2": TEMPLATE})],
                            template_file="tailmorph_report.html.j2", exclude_input=True, exclude_input_prompt=True,
                            exclude_output_prompt=True)
    body, _ = exporter.from_notebook_node(nb)
    path = Path(path)
    path.write_text(body)
    return path


def _value(v) -> str:
    if isinstance(v, (list, tuple)):
        return "<br>".join(f"<code>{html.escape(str(x))}</code>" for x in v)
    return f"<code>{html.escape(str(v))}</code>"


def header_cell(name: str, parameters: dict, facts: dict, index: bool):
    """The markdown cell put under a report's title: banner, parameters (once), provenance, links.

    ``facts``: :func:`~tailmorph.reports.context.store_facts` of the store the report reads ({} if none).
    """
    import nbformat

    from ..provenance import code_provenance, describe
    from .context import smoke_banner

    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{_value(v)}</td></tr>" for k, v in parameters.items())
    links = [f"<a href='{html.escape(name)}.ipynb'>the executed notebook, with its code</a>"]
    if index:
        links.insert(0, "<a href='index.html'>all reports</a>")
    stored = ""
    if facts.get("error"):
        stored = f"<b>Results store</b> <code>{html.escape(facts['path'])}</code>: {html.escape(facts['error'])}<br>"
    elif facts:
        stored = (f"<b>Results from</b> <code>{html.escape(facts['path'])}</code> (campaign "
                  f"<b>{html.escape(facts['preset'])}</b>, time step {facts['dt']:g} s, {facts['targets']} target(s)), "
                  "solved by " + "; ".join(html.escape(c) for c in facts["code"]) + "<br>")
    text = (smoke_banner(facts.get("smoke", []))
            + "<div class='tm-header'><b>Parameters of this report</b><table>" + rows + "</table>" + stored
            + f"Generated {time.strftime('%Y-%m-%d %H:%M')} by {html.escape(describe(code_provenance()))}. "
            + " · ".join(links) + "</div>")
    cell = nbformat.v4.new_markdown_cell(text)
    cell.metadata["tags"] = [HEADER_TAG]
    cell["id"] = "tailmorph-header"
    return cell


def insert_header(nb, cell) -> None:
    """Put ``cell`` after the notebook's first cell (its title), replacing an earlier header."""
    nb.cells = [c for c in nb.cells if HEADER_TAG not in c.get("metadata", {}).get("tags", [])]
    nb.cells.insert(1 if nb.cells and nb.cells[0].cell_type == "markdown" else 0, cell)


def intro_of(nb) -> str:
    """The notebook's introduction: its first markdown cell without the ``#`` title line (markdown)."""
    for c in nb.cells:
        if c.cell_type == "markdown":
            return "\n".join(line for line in c.source.splitlines() if not line.startswith("# ")).strip()
    return ""


def headline_of(nb) -> str:
    """The text/markdown (else text/plain) output of the cells tagged :data:`HEADLINE_TAG`, as markdown."""
    parts = []
    for c in nb.cells:
        if c.cell_type != "code" or HEADLINE_TAG not in c.get("metadata", {}).get("tags", []):
            continue
        for o in c.get("outputs", []):
            data = o.get("data", {})
            text = data.get("text/markdown") or data.get("text/plain") or (o.get("text") if o.get("output_type") == "stream" else None)
            if text:
                parts.append("".join(text) if isinstance(text, list) else str(text))
    return "\n\n".join(parts).strip()


def _md(text: str) -> str:
    from nbconvert.filters.markdown_mistune import markdown2html_mistune

    return markdown2html_mistune(text) if text else ""


def _store_rows(label: str, facts: dict | None) -> str:
    if not facts:
        return ""
    if "error" in facts:
        return f"<tr><th>{label}</th><td><code>{html.escape(facts['path'])}</code>: {html.escape(facts['error'])}</td></tr>"
    c = facts["counts"]
    configs = ", ".join(facts["configurations"][:8]) + (" …" if len(facts["configurations"]) > 8 else "")
    text = (f"<code>{html.escape(facts['path'])}</code><br>campaign <b>{html.escape(facts['preset'])}</b>"
            + (f": {html.escape(facts['description'])}" if facts.get("description") else "")
            + f"<br>time step {facts['dt']:g} s, {facts['targets']} target(s), {len(facts['configurations'])} "
            f"configuration(s) ({html.escape(configs)}); {c['done']} of {c['total']} tasks done, {c['succeeded']} kept, "
            f"{c['failed']} not, {c['pending']} pending")
    code = "<br>".join(html.escape(line) for line in facts["code"]) or "no result stored yet"
    if facts.get("smoke"):
        text += ("<br><b style='color:#b00020'>SMOKE TEST — not findings:</b> "
                 + html.escape("; ".join(facts["smoke"])))
    return (f"<tr><th>{label}</th><td>{text}</td></tr>"
            f"<tr><th>code of its results</th><td>{code}</td></tr>")


def write_index(runs, out_dir: Path, *, titles: dict, preset: str, store_facts: dict | None,
                specimen_kinds: list[tuple[Path, str]], prediction: tuple[Path, dict] | None = None,
                extra: dict | None = None, note: str | None = None) -> Path:
    """``index.html``: what the reports show (data, preset, date, version) and one paragraph per report.

    ``runs``: :class:`~tailmorph.reports.runner.NotebookRun` per report; ``specimen_kinds``:
    ``(file, kind)`` per specimen file; ``prediction``: (prediction.json, facts of its store);
    ``extra``: further rows ``{label: text}``; ``note``: a line shown above the facts (the specimen files' note).
    """
    import nbformat

    from ..provenance import code_provenance, describe
    from .context import KIND_COLOURS, smoke_banner

    smoke = (store_facts or {}).get("smoke") or []
    kinds = "".join(
        f"<div><span style='background:{KIND_COLOURS[k][0]};border:1px solid {KIND_COLOURS[k][1]};padding:0 6px'>"
        f"<b>{html.escape(k)}</b></span> <code>{html.escape(str(Path(p).resolve()))}</code></div>" for p, k in specimen_kinds)
    rows = (f"<tr><th>generated</th><td>{time.strftime('%Y-%m-%d %H:%M')} by {html.escape(describe(code_provenance()))}</td></tr>"
            f"<tr><th>preset</th><td><b>{html.escape(preset)}</b></td></tr>"
            + _store_rows("results store", store_facts)
            + (f"<tr><th>specimen files</th><td>{kinds}</td></tr>" if kinds else ""))
    if prediction is not None:
        rows += (f"<tr><th>prediction</th><td><code>{html.escape(str(Path(prediction[0]).resolve()))}</code></td></tr>"
                 + _store_rows("prediction store", prediction[1]))
    for label, text in (extra or {}).items():
        rows += f"<tr><th>{html.escape(label)}</th><td>{html.escape(str(text))}</td></tr>"
    sections = []
    for r in runs:
        title = html.escape(titles.get(r.name, r.name))
        head = f'<a href="{html.escape(r.html.name)}">{title}</a>' if r.html else title
        status = "ok" if r.ok else f"<span style='color:#b00020'><b>FAILED</b>: {html.escape(r.error or '')}</span>"
        intro = headline = ""
        if r.ipynb.exists():
            nb = nbformat.read(str(r.ipynb), as_version=4)
            intro, headline = intro_of(nb), headline_of(nb)
        sections.append(
            f"<section><h3>{head}</h3><p class='meta'>{status} · {r.seconds:.1f} s · "
            f'<a href="{html.escape(r.ipynb.name)}">notebook with code</a></p>{_md(intro)}'
            + (f"<div class='headline'>{_md(headline)}</div>" if headline else "") + "</section>")
    doc = (
        "<!doctype html><html lang='en'><head><meta charset='utf-8'><title>tailmorph reports</title>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 16px;line-height:1.4}"
        "table.facts{border-collapse:collapse;width:100%;table-layout:fixed}table.facts th{text-align:left;width:11em;"
        "vertical-align:top;padding:4px 8px 4px 0}table.facts td{padding:4px 0;overflow-wrap:anywhere}"
        "section{border-top:1px solid #ddd;padding-top:4px}p.meta{color:#555;font-size:0.9em;margin:0}"
        ".headline{background:#f1f5fb;border-left:4px solid #4a6fa5;padding:2px 10px}</style></head><body>"
        f"<h1>tailmorph reports</h1>{smoke_banner(smoke)}"
        + (f"<p style='background:#fff3cd;padding:8px;border:1px solid #e0c060'>{html.escape(note)}</p>" if note else "")
        + f"<table class='facts'>{rows}</table>"
        "<h2>Reports</h2>" + "".join(sections) + "</body></html>"
    )
    path = Path(out_dir) / "index.html"
    path.write_text(doc)
    return path
