"""The terminal view of a prediction document (``prediction.json``): the answer in words first, then the numbers.

Every number carries its unit (in the column header or beside it). Older documents
(written before the ``in_words`` record) still print: their missing fields are left out.
"""

from __future__ import annotations

from ..schema import PVAL, STATISTIC
from .words import DEFINITION


def _list(values, fmt: str, most: int = 12) -> str:
    shown = ", ".join(format(v, fmt) for v in values[:most])
    return shown + (" …" if len(values) > most else "")


def format_prediction(doc: dict) -> str:
    """Terminal text of a prediction document: per specimen its answer, caution, scaling and rank in words,
    then one table row (tracking error, improvement, t, p, tip speed, rank) and the link lengths."""
    lines = []
    if doc.get("synthetic"):
        lines.append("NOTE: the specimen data are SYNTHETIC (generated, not measured).")
    chain = doc.get("chain") or {}
    if chain and chain.get("basis") != "identity":
        lines.append(f"joint-space basis: {chain['basis']} with {chain['modes']} mode(s) per plane, {chain['actuation']} "
                     "actuation (docs/model.md, 'Long chains'); the uniform tail is solved in the same basis.")
    for p in doc["predictions"]:
        words = p.get("in_words")
        if not words:
            continue
        lines.append(f"{p['specimen']} ({p['n_links']} links): {words['answer']}.")
        if words.get("caution"):
            lines.append(f"  CAUTION: {words['caution']}.")
        lines.append(f"  lengths: {words['scaling']}.")
        lines.append(f"  {words['rank']}.")
    lines += [
        "",
        f"{doc.get('definition', DEFINITION)};",
        "the CI is the t interval of the per-target % (each target weighs alike); t and p: paired t-test of the raw",
        "tracking errors (uniform − specimen; t > 0: the measured tail is better), ruled by the hardest targets: they can disagree;",
        "tracking error in rad²·s, median [IQR] over the converged targets; tip speed: median of the max, m/s.",
        f"{'specimen':<22}{'links':>6}{'error rad²·s [IQR]':>26}{'uniform rad²·s [IQR]':>26}{'improv. %':>10}"
        f"{'t':>8}{'p':>10}{'tip m/s':>9}{'rank':>7}",
    ]
    for p in doc["predictions"]:
        cost = f"{p['cost_median']:.4g} [{p['cost_iqr']:.3g}]"
        ucost = f"{p['uniform_cost_median']:.4g} [{p['uniform_cost_iqr']:.3g}]"
        rank = f"{p['rank_in_store']}/{p['specimens_in_store']}" if p.get("rank_in_store") else "-"
        lines.append(f"{p['specimen']:<22}{p['n_links']:>6}{cost:>26}{ucost:>26}{p['improvement_pct_mean']:>10.2f}"
                     f"{p[STATISTIC]:>8.2f}{p[PVAL]:>10.3g}{p['tip_speed_median']:>9.3g}{rank:>7}")
        lines.append(f"  grouping: {_list(p['grouping'], 's')}")
        if "link_lengths_mm" in p:
            lines.append(f"  lengths as measured [mm]: {_list(p['link_lengths_mm'], '.4g')}")
        lines.append(f"  lengths as modelled [m]: {_list(p['lengths'], '.3f')}")
        lines.append(f"  converged {p['converged']}/{p['targets']} targets (uniform {p['uniform_converged']}), "
                     f"pairs {p['pairs']}; joint effort [N²·m²·s]: {_list(p['joint_effort'], '.3g', 8)}")
    return "\n".join(lines)
