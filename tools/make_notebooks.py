"""Write the report notebooks in notebooks/ (run once after editing this file).

The notebooks are the source of truth users open in JupyterLab; this script
only exists so their code can be reviewed as plain Python in diffs.
"""
from pathlib import Path

import nbformat as nbf

OUT = Path(__file__).resolve().parents[1] / "notebooks"

PARAMS = '''# Parameters (papermill injects values below this cell)
store = "reports/quick.sqlite"          # campaign results store (SQLite)
specimens = "data/specimens/synthetic_example_specimens.xlsx"
out_dir = "reports"                     # figures and GIFs are written here
preset = "quick"                        # name of the campaign preset that filled the store
'''

SETUP = '''%matplotlib inline
import warnings
from pathlib import Path
import numpy as np
import pandas as pd
import matplotlib.pyplot as plt
import seaborn as sns
from IPython.display import Image, Markdown, display
sns.set_theme(context="notebook", style="whitegrid")
# Every column shown (no "…"), long texts whole; the HTML page scrolls a wide table inside its own box.
pd.set_option("display.max_columns", None)
pd.set_option("display.width", None)
pd.set_option("display.max_colwidth", None)
pd.set_option("display.max_rows", 500)
warnings.filterwarnings("ignore", category=DeprecationWarning)
out = Path(out_dir); out.mkdir(parents=True, exist_ok=True)
'''


def nb(cells):
    book = nbf.v4.new_notebook()
    book.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    out = []
    for kind, src in cells:
        if kind == "md":
            out.append(nbf.v4.new_markdown_cell(src))
        else:
            c = nbf.v4.new_code_cell(src)
            if kind in ("params", "headline"):  # the index quotes a report's "headline" cell
                c.metadata["tags"] = ["parameters" if kind == "params" else "headline"]
            out.append(c)
    for i, cell in enumerate(out):  # stable ids: regenerating a notebook changes only what was edited
        cell["id"] = f"cell-{i:02d}"
    book.cells = out
    return book


TARGETS = nb([
    ("md", "# Target torso trajectories\nThe default set of 100 fifth-degree Fourier targets (docs/model.md §3), shipped with tailmorph as data (`tailmorph/data/targets_default.json`)."),
    ("params", PARAMS + 'pose_target = 0                         # target drawn in 3D\n'),
    ("code", SETUP),
    ("code", '''from tailmorph.targets import default_targets, check_bounds, AXES
from tailmorph.reports.figures import plot_targets, plot_target_poses
targets = default_targets()
bounds = pd.DataFrame([dict(target=t.target_id, max_angle_deg=np.degrees(a), max_rate_deg_s=np.degrees(r))
                       for t, (a, r) in ((t, check_bounds(t)) for t in targets)])
display(bounds.describe().round(1))'''),
    ("headline", '''display(Markdown(f"**{len(targets)} targets** of {targets[0].duration:g} s each; the largest torso angle of any "
                 f"target is {bounds.max_angle_deg.max():.0f}° and the fastest rate {bounds.max_rate_deg_s.max():.0f}°/s."))'''),
    ("code", '''fig, axes = plt.subplots(1, 3, figsize=(14, 3.8), sharey=True, constrained_layout=True)
for ax, axis in zip(axes, AXES):
    plot_targets(targets, axis, ax=ax)
fig.savefig(out / "targets_all.png", dpi=120)'''),
    ("md", "Torso orientation of one target at three instants (start, middle, end)."),
    ("code", '''fig = plt.figure(figsize=(5, 5))
ax = fig.add_subplot(111, projection="3d")
plot_target_poses(targets[pose_target], times=(0.0, 0.25, 0.5), ax=ax)
fig.savefig(out / "target_poses.png", dpi=120)'''),
])

UNIFORM = nb([
    ("md", "# Equal-length tails: effect of the number of links\nTracking error and maximum tail-tip speed against the number of equal links; one-way ANOVA with Tukey HSD, and a repeated-measures alternative (every configuration sees the same targets). Failed solves are listed and excluded from every statistic."),
    ("params", PARAMS),
    ("code", SETUP),
    ("code", '''from tailmorph.campaign import load, load_solution
from tailmorph import stats
results = load(store)
display(Markdown(f"**Store** `{store}` (preset `{preset}`): {len(results)} (configuration, target) results, "
                 f"{int((~results.success).sum())} failed."))
summary = results.groupby(["config"]).agg(targets=("target", "nunique"), converged=("success", "sum")).reset_index()
display(summary)
failed = results.loc[~results.success, ["config", "target", "status"]]
if len(failed):
    display(Markdown("**Failed solves** (excluded from the statistics):")); display(failed)
uniform = results[results.lengths_mode == "uniform"]'''),
    ("headline", '''from tailmorph.stats.findings import by_links
from tailmorph.reports.headlines import links_headline
display(Markdown(links_headline(by_links(uniform))))'''),
    ("code", '''fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
stats.plot_metric_by_links(uniform, "cost", ax=axes[0])
stats.plot_metric_by_links(uniform, "tip_speed_max", ax=axes[1])
fig.savefig(out / "uniform_boxplots.png", dpi=120)'''),
    ("code", '''display(stats.describe_by_links(uniform, "cost").round(5))
display(stats.describe_by_links(uniform, "tip_speed_max").round(4))'''),
    ("md", "## One-way ANOVA and Tukey HSD"),
    ("code", '''for metric in ("cost", "tip_speed_max"):
    display(Markdown(f"**{stats.metric_label(metric)}**"))
    display(stats.anova_by_links(uniform, metric))
    tk = stats.tukey_by_links(uniform, metric)
    display(tk)
    display(stats.significance_matrix(tk))'''),
    ("md", "## Repeated measures (targets as subjects)"),
    ("code", '''for metric in ("cost", "tip_speed_max"):
    display(stats.repeated_measures_by_links(uniform, metric))
    display(stats.pairwise_wilcoxon(uniform, metric))'''),
    ("md", "## Constraint activity of the longest equal-link tail\nJoint angles, velocities, torques and total effort over time against their limits (dotted)."),
    ("code", '''ok = uniform[uniform.success]
n_max = int(ok.n_links.max())
row = ok[ok.n_links == n_max].sort_values("target").iloc[0]
sol = load_solution(store, row.config, int(row.target))
display(Markdown(f"`{row.config}`, target {int(row.target)}: tracking error {row.cost:.4g} rad²·s, "
                 f"max tip speed {row.tip_speed_max:.3g} m/s"))
from tailmorph.reports.figures import plot_constraint_activity, plot_tracking, plot_motion_snapshots
axes = plot_constraint_activity(sol)
axes[0].figure.savefig(out / "constraint_activity.png", dpi=120)'''),
    ("code", '''fig = plt.figure(figsize=(12, 5))
ax1 = fig.add_subplot(1, 2, 1); plot_tracking(sol, ax=ax1)
ax2 = fig.add_subplot(1, 2, 2, projection="3d"); plot_motion_snapshots(sol, ax=ax2)
fig.savefig(out / "tail_motion.png", dpi=120)'''),
    ("md", "Animation of the same solution (the dashed box is the target torso orientation)."),
    ("code", '''from tailmorph.reports.animation import animate
gif = animate(sol, out / f"motion_{row.config}_target{int(row.target)}.gif", frames=40)
display(Image(filename=str(gif)))'''),
])

VARIABLE = nb([
    ("md", "# Optimised link lengths vs equal lengths\nFor each number of links, the lengths are decision variables (total length fixed at 1.5 m, each ≥ 0.2 m). Paired t-tests (df = targets − 1) compare variable and uniform lengths on the same targets."),
    ("params", PARAMS),
    ("code", SETUP),
    ("code", '''from tailmorph.campaign import load, load_effort
from tailmorph import stats
from tailmorph.reports.figures import plot_lengths
results = load(store)
effort = load_effort(store)
variable = results[(results.lengths_mode == "variable") & results.success]
palette = stats.link_palette()
lengths_by_n = {int(n): np.vstack(g["lengths"].to_list()) for n, g in variable.groupby("n_links")}
ax = plot_lengths(lengths_by_n, palette=palette)
ax.set_title("optimised lengths, base to tip (thin: each target; thick: mean)")
ax.figure.savefig(out / "optimised_lengths.png", dpi=120)'''),
    ("code", '''paired = stats.paired_variable_vs_uniform(results, effort=effort)
display(paired.round(5))'''),
    ("headline", '''from tailmorph.reports.headlines import variable_headline
display(Markdown(variable_headline(paired)))'''),
    ("code", '''ns = sorted(set(variable.n_links) & set(results[results.lengths_mode == "uniform"].n_links))
fig, axes = plt.subplots(2, max(1, len(ns)), figsize=(4 * max(1, len(ns)), 7), squeeze=False, constrained_layout=True)
for k, n in enumerate(ns):
    stats.plot_paired(results, "cost", n, ax=axes[0, k])
    stats.plot_paired(results, "tip_speed_max", n, ax=axes[1, k])
fig.savefig(out / "paired_variable_uniform.png", dpi=120)'''),
    ("md", "Per-joint control effort ∫(u_pitch² + u_yaw²) dt, uniform vs variable lengths."),
    ("code", '''ok = results.loc[results.success, ["config", "target"]]
eff = effort.merge(ok, on=["config", "target"])
eff = eff[eff.n_links.isin(ns)]
g = sns.catplot(data=eff, x="joint", y="effort", hue="lengths_mode", col="n_links", kind="bar", height=3.2, aspect=1.0, errorbar="sd")
g.set_axis_labels("joint (1 = base)", "effort [N²·m²·s]")
g.savefig(out / "joint_effort.png", dpi=120)'''),
])

def _params_with_specimen_files():
    """PARAMS with ``specimens = None``: the report passes one file or a list; None = the shipped examples."""
    lines = [line for line in PARAMS.splitlines() if not line.startswith("specimens ")]
    lines.insert(2, "specimens = None                        # a file, a list of files, or None: the shipped "
                    "SYNTHETIC and REAL examples")
    return "\n".join(lines) + "\n"


SPECIMEN_PARAMS = _params_with_specimen_files()

LOAD_SPECIMEN_FILES = '''from tailmorph.specimens import load_specimens, is_synthetic
from tailmorph.specimens.examples import example_paths
files = example_paths() if specimens is None else [specimens] if isinstance(specimens, (str, Path)) else list(specimens)
from tailmorph.reports.context import specimen_kind, kind_banner
frames = {}   # file name -> (SYNTHETIC, REAL or USER DATA, tidy frame); files are never pooled
for f in files:
    d = load_specimens(f)
    frames[Path(f).name] = (specimen_kind(f, d), d)
ids = pd.concat([d[["specimen"]].drop_duplicates().assign(file=name) for name, (_, d) in frames.items()])
dup = ids[ids.specimen.duplicated(keep=False)]
if len(dup):
    raise ValueError(f"specimen ids in more than one file: {dup.groupby('specimen').file.apply(list).to_dict()}")
'''

SPECIMENS = nb([
    ("md", "# Specimens: caudal vertebral profiles\nCentrum lengths normalised by the first caudal vertebra (Ca1), compared between inertial manoeuvrers and non-specialists (docs/model.md §7). Every specimen file is marked **SYNTHETIC** (generated), **REAL** (measured, its source documented in the file's README sheet) or **USER DATA** (source not stated in the file), and files are never pooled: each gets its own figures and its own group comparison."),
    ("params", SPECIMEN_PARAMS),
    ("code", SETUP),
    ("code", LOAD_SPECIMEN_FILES + '''from tailmorph.specimens import specimen_metrics, compare_groups, plot_profiles, plot_metric_by_group
for name, (kind, d) in frames.items():
    display(Markdown(kind_banner(kind, name, d.specimen.nunique(), len(d), "; ".join(sorted(set(d.source.astype(str)))))))
display(pd.DataFrame([dict(file=name, data=kind, specimens=d.specimen.nunique(), vertebrae=len(d),
                           species=d.species.nunique(), groups=", ".join(sorted(d.group.unique())))
                      for name, (kind, d) in frames.items()]))
metrics = pd.concat([specimen_metrics(d).assign(data=kind, file=name) for name, (kind, d) in frames.items()],
                    ignore_index=True)
display(metrics[["data", "file"] + [c for c in metrics.columns if c not in ("data", "file", "source")]].round(3))'''),
    ("headline", '''display(Markdown("; ".join(f"**{kind}** `{name}`: {d.specimen.nunique()} specimens ({d.species.nunique()} species), "
                           f"median {d.groupby('specimen').size().median():.0f} caudal vertebrae per specimen"
                           for name, (kind, d) in frames.items()) + "."))'''),
    ("code", '''colour = {"SYNTHETIC": "#c00000", "REAL": "#1e7b34", "USER DATA": "#4a6fa5"}
fig, axes = plt.subplots(1, len(frames), figsize=(6.5 * len(frames), 4.5), squeeze=False, constrained_layout=True)
for ax, (name, (kind, d)) in zip(axes[0], frames.items()):
    plot_profiles(d, ax=ax)
    ax.set_title(f"{kind}: {name}", color=colour[kind], fontsize=10)
fig.savefig(out / "specimen_profiles.png", dpi=120)'''),
    ("code", '''shown = ("max_neighbour_diff", "n_vertebrae", "longest_position")
fig, axes = plt.subplots(len(frames), len(shown), figsize=(15, 3.8 * len(frames)), squeeze=False, constrained_layout=True)
for row, (name, (kind, d)) in zip(axes, frames.items()):
    for ax, m in zip(row, shown):
        plot_metric_by_group(metrics[metrics.file == name], m, ax=ax)
        ax.set_title(f"{kind}: {name}", color=colour[kind], fontsize=9)
fig.savefig(out / "specimen_metrics.png", dpi=120)'''),
    ("md", "## Group comparison (Welch's two-sample t-test), one per file\nSpecimens of other groups (e.g. `aquatic` tails) are left out of the two-group test; the note under each table says how many."),
    ("code", '''for name, (kind, d) in frames.items():
    comp = compare_groups(metrics[metrics.file == name])
    display(Markdown(f"**{kind}: `{name}`**"))
    first = [c for c in ("metric", "group_a", "group_b", "n_a", "n_b", "mean_a", "mean_b", "mean_diff", "statistic", "df", "pval") if c in comp]
    display(comp[first + [c for c in comp.columns if c not in first and c != "note"]].round(4))
    for note in sorted(set(comp.note) - {""}):
        display(Markdown(f"*note:* {note}"))'''),
])

PREDICT = nb([
    ("md", "# Prediction from a skeletal series\nA specimen's measured vertebral lengths become a tail (scaled to the body plan) and its inertial-manoeuvring capability is scored on the target set, against an equal-length tail with the same number of links, body and limits. Each predicted specimen is marked **SYNTHETIC**, **REAL** or **USER DATA** by looking it up in the specimen files given to the report (REAL only where the file's README sheet documents the source)."),
    ("params", SPECIMEN_PARAMS + 'prediction = "reports/predict/prediction.json"   # written by tailmorph predict\n'),
    ("code", SETUP),
    ("code", LOAD_SPECIMEN_FILES + '''import json
from tailmorph.campaign import load
pred = json.loads(Path(prediction).read_text())
origin = {str(s): dict(data=kind, file=name, species=g.species.iloc[0], source=g.source.iloc[0], vertebrae=len(g))
          for name, (kind, d) in frames.items() for s, g in d.groupby("specimen", sort=False)}
unknown = dict(data="SYNTHETIC" if pred.get("synthetic") else "not in the report's specimen files", species=None, source=None)
marks = {p["specimen"]: origin.get(p["specimen"], unknown) for p in pred["predictions"]}
for spec, o in marks.items():
    if o.get("file"):  # the banner of the file the series comes from
        display(Markdown(f"**{spec}** ({o['species']}, {o['vertebrae']} vertebrae), from:"))
        display(Markdown(kind_banner(o["data"], o["file"], sources=o["source"])))
    else:
        display(Markdown(f"**{spec}**: {o['data']}."))
display(Markdown(f"**Specimens predicted:** {', '.join(p['specimen'] for p in pred['predictions'])}"))
summary = pd.DataFrame([{"data": marks[p["specimen"]]["data"], **{k: v for k, v in p.items() if not isinstance(v, (list, dict))}}
                        for p in pred["predictions"]])
first = [c for c in ("data", "specimen", "n_links", "improvement_pct_mean", "pairs", "pval", "cost_median", "uniform_cost_median") if c in summary]
display(summary[first + [c for c in summary.columns if c not in first]])'''),
    ("headline", '''from tailmorph.reports.headlines import prediction_headline
display(Markdown(prediction_headline(pred)))'''),
    ("code", '''for p in pred["predictions"]:
    grouping = pd.DataFrame({"link": range(1, len(p["lengths"]) + 1), "vertebrae": p["grouping"], "length_m": p["lengths"]})
    how = "one link per vertebra" if p.get("mode") == "per-vertebra" else "vertebrae lumped into links"
    display(Markdown(f"**{p['specimen']}** ({marks[p['specimen']]['data']}): {how}")); display(grouping)'''),
    ("code", '''results = load(pred["store"])
ok = results[results.success & results.config.isin([c for p in pred["predictions"] for c in (p["config"], p["uniform_config"])])]
fig, axes = plt.subplots(1, 2, figsize=(12, 4), constrained_layout=True)
sns.boxplot(data=ok, x="config", y="cost", ax=axes[0], color="0.85")
sns.stripplot(data=ok, x="config", y="cost", ax=axes[0], color="C0", size=4)
axes[0].set_ylabel("tracking error [rad²·s]"); axes[0].set_xlabel("design")
sns.boxplot(data=ok, x="config", y="tip_speed_max", ax=axes[1], color="0.85")
sns.stripplot(data=ok, x="config", y="tip_speed_max", ax=axes[1], color="C1", size=4)
axes[1].set_ylabel("max tip speed [m/s]"); axes[1].set_xlabel("design")
for ax in axes: ax.tick_params(axis="x", rotation=20)
fig.savefig(out / "prediction.png", dpi=120)'''),
    ("code", '''fig, ax = plt.subplots(figsize=(6, 4))
for p in pred["predictions"]:
    ax.plot(range(1, len(p["lengths"]) + 1), p["lengths"], "-o", label=p["specimen"])
ax.set_xlabel("link (1 = base)"); ax.set_ylabel("link length [m]"); ax.legend(fontsize=8)
ax.set_xticks(range(1, max(len(p["lengths"]) for p in pred["predictions"]) + 1))  # links are counted
fig.savefig(out / "prediction_lengths.png", dpi=120)'''),
    ("code", '''# Per-vertebra predictions: beside the same series lumped into k rigid links (prediction.json "lumped")
lumped = pred.get("lumped")
if lumped:
    display(Markdown(f"## Every vertebra a joint, or {lumped['links']} rigid links?\\n" + "\\n".join(f"- {w}" for w in lumped["in_words"])
                     + f"\\n\\nThe lumped prediction is a complete `--links {lumped['links']}` prediction in its own store "
                       f"(`{lumped['store']}`); + % = the per-vertebra tail tracks better, paired over the targets both solved."))
    display(pd.DataFrame(lumped["comparison"]).drop(columns=["targets"]))
    both = pd.concat([load(pred["store"]).assign(model="per vertebra"), load(lumped["store"]).assign(model=f"{lumped['links']} links")])
    names = {c: r["specimen"] for r in lumped["comparison"] for c in (r["per_vertebra_config"], r["lumped_config"])}
    both = both[both.success & both.config.isin(list(names))].assign(specimen=lambda d: d.config.map(names))
    fig, ax = plt.subplots(figsize=(6, 4))
    sns.stripplot(data=both, x="specimen", y="cost", hue="model", dodge=True, ax=ax, size=5)
    ax.set_ylabel("tracking error [rad²·s]"); ax.set_xlabel("specimen")
    fig.savefig(out / "prediction_vs_lumped.png", dpi=120)
else:
    display(Markdown("(No per-vertebra prediction here, so no comparison with lumped links.)"))'''),
])

STUDY = nb([
    ("md", "# The study's findings\nOne table per question of the study: how much each added link helps, how much optimised lengths help, which length pattern is optimal, where the effort goes. Only results that passed validation (converged, every interval accurate to 1e-3 rad, angular momentum conserved) enter; each table says how many were left out. The model and every choice behind these numbers are described in the repository's `docs/model.md`."),
    ("params", PARAMS + "long_chain_links = None               # section 3b: variable tails of this many links or more (None: the package's LONG_CHAIN_LINKS)\n"
     "long_chain_stores = []                # section 3b: more stores of the same problems (e.g. a vertebrae30 store), combined with store\n"),
    ("code", SETUP),
    ("code", '''from tailmorph.campaign import load, load_effort, load_lengths, load_starts
from tailmorph.campaign.load import with_torso_drift
from tailmorph.stats.findings import compute_findings
results = with_torso_drift(load(store), store)   # fills the torso drift for records written before it existed
effort, lengths, starts = load_effort(store), load_lengths(store), load_starts(store)
f = compute_findings(results, effort, lengths)
display(Markdown(f"**Store** `{store}` (preset `{preset}`): {len(results)} (configuration, target) results on "
                 f"{results.target.nunique()} targets; {int(results.success.sum())} kept, "
                 f"{int((~results.success).sum())} not (listed below)."))
failed = results.loc[~results.success, ["config", "target", "status"]]
if len(failed):
    display(failed)'''),
    ("headline", '''from tailmorph.reports.headlines import links_headline, variable_headline
display(Markdown(links_headline(f.by_links) + " " + variable_headline(f.variable_vs_uniform)))'''),
    ("md", "## 1. Tracking error by number of links\nMean and median tracking error (rad²·s) and their change against one link of the same mode; mean maximum tip speed; fraction of the collocation points at which the total-effort limit is active."),
    ("code", '''display(f.by_links.round(4))
fig, axes = plt.subplots(1, 3, figsize=(15, 4), constrained_layout=True)
for mode, g in f.by_links.groupby("lengths_mode"):
    axes[0].plot(g.n_links, g.mean_cost, "o-", label=f"{mode} (mean)")
    axes[0].plot(g.n_links, g.median_cost, "o--", alpha=0.6, label=f"{mode} (median)")
    axes[1].plot(g.n_links, g.mean_tip_speed, "o-", label=mode)
    axes[2].plot(g.n_links, g.effort_limit_active, "o-", label=mode)
axes[0].set(xlabel="links n", ylabel="tracking error [rad²·s]", yscale="log", title="tracking error")
axes[1].set(xlabel="links n", ylabel="max tip speed [m/s]", title="tip speed")
axes[2].set(xlabel="links n", ylabel="fraction of points", title="total-effort limit active")
for ax in axes:
    ax.legend(fontsize=8); ax.set_xticks(sorted(f.by_links.n_links.unique()))  # links are counted
fig.savefig(out / "study_by_links.png", dpi=120)'''),
    ("md", "## 2. Optimised vs equal lengths\nPaired t-test on the tracking error (variable − uniform) over the targets solved in both modes; `dropped_because` lists the targets left out and their status."),
    ("code", '''display(f.variable_vs_uniform.round(5))'''),
    ("md", "## 3. The optimised length pattern\nMean optimised length per position (base = 1) and how often each position is the shortest and the longest link."),
    ("code", '''display(f.length_pattern.round(3))
if len(f.length_pattern):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), constrained_layout=True)
    for n, g in f.length_pattern.groupby("n_links"):
        axes[0].errorbar(g.position, g.mean_length, yerr=g.sd_length, marker="o", capsize=3, label=f"n = {n}")
        axes[1].bar(g.position + 0.15 * (n - 3), g.frac_shortest, width=0.15, label=f"n = {n}")
    axes[0].set(xlabel="link position (1 = base)", ylabel="optimised length [m] (mean ± SD)")
    axes[1].set(xlabel="link position (1 = base)", ylabel="fraction of targets where shortest")
    for ax in axes:
        ax.legend(fontsize=8); ax.set_xticks(sorted(f.length_pattern.position.unique()))  # positions are counted
    fig.savefig(out / "study_length_pattern.png", dpi=120)'''),
    ("md", "## 3b. Long chains: does the optimised profile rise and fall?\nFor variable tails of `long_chain_links` links or more (one link per vertebra, the `vertebrae` preset; `tailmorph.reports.long_chains`): each optimised profile is measured as a specimen's vertebrae are (`tailmorph.specimens.metrics.profile_metrics`, normalised by the first link). *Rise and fall* (crescendo–decrescendo): the longest link is neither the first nor the last, lengths rise towards it (crescendo slope > 0) and fall after it (decrescendo slope < 0). *Links at the bound*: links within `AT_BOUND_TOL` (0.1 mm) of the shortest length the optimiser was allowed. The gain of optimised over equal lengths at each n, target by target, follows; its test is the variable-vs-uniform table of section 2."),
    ("code", '''from tailmorph.campaign import Store
from tailmorph.reports.long_chains import LONG_CHAIN_LINKS, by_n, optimised_vs_equal, profiles
min_links = LONG_CHAIN_LINKS if long_chain_links is None else long_chain_links
with Store.open(store) as s:
    bound = s.spec().settings.limits.min_link_length  # the optimiser's shortest allowed link, m
long_results = results
if long_chain_stores:  # answers of the same problems under another time limit (tailmorph.campaign.load_combined)
    from tailmorph.campaign import load_combined
    combined = load_combined([store, *long_chain_stores])
    long_results = combined.results
    display(Markdown(f"Combined with {', '.join(map(str, long_chain_stores))}: {len(combined.replaced)} failed task(s) "
                     "of one store replaced by another's answer."))
prof = profiles(long_results, bound, min_links)
if len(prof):
    summary = prof.groupby(["config", "n_links"]).agg(targets=("target", "size"), rise_and_fall=("rise_and_fall", "sum"),
                                          links_at_bound_mean=("links_at_bound", "mean"),
                                          longest_position_median=("longest_position", "median"),
                                          max_length_norm_median=("max_length_norm", "median")).reset_index()
    display(Markdown(f"Minimum link length (the bound): {bound:g} m."))
    display(summary)
    try:
        pairs = optimised_vs_equal(long_results, bound, min_links)
    except ValueError as exc:  # e.g. two configurations of one kind in the store: said, and the report goes on
        display(Markdown(f"(No target-by-target table: {exc}.)"))
        pairs = prof.iloc[:0]
    if len(pairs):  # target by target, where both equal and optimised lengths were kept
        display(Markdown("Optimised against equal lengths, target by target (change < 0: optimised lengths track better):"))
        display(pairs.drop(columns="lengths"))
        display(by_n(pairs))
    fig, ax = plt.subplots(figsize=(7, 4))
    for (config, n), g in prof.groupby(["config", "n_links"]):
        ls = np.array(g.lengths.tolist())  # targets × links, m
        mean = ls.mean(axis=0)
        ax.plot(np.arange(n) / max(n - 1, 1), mean / mean[0], "o-", ms=3, label=f"{config} ({len(g)} targets)")
    ax.axhline(1.0, color="0.5", ls="--", lw=1, label="equal lengths")
    ax.set_xlabel("position along the tail (0 = base, 1 = tip)"); ax.set_ylabel("mean optimised length / first link")
    ax.legend(fontsize=8)
    fig.savefig(out / "study_long_chains.png", dpi=120)
else:
    display(Markdown(f"(No variable tail of {min_links} links or more in this store: run the `vertebrae` preset.)"))'''),
    ("md", "## 4. Effort by joint\nMean per-joint effort ∫(u_pitch² + u_yaw²) dt (N²·m²·s) and its mean share of the chain's total."),
    ("code", '''display(f.effort_by_joint.round(3))
g = sns.catplot(data=f.effort_by_joint, x="joint", y="mean_share", hue="lengths_mode", col="n_links", kind="bar",
                height=3, aspect=0.9)
g.set_axis_labels("joint (1 = base)", "share of total effort")
g.savefig(out / "study_effort_share.png", dpi=120)'''),
    ("md", "## 5. Validation and sensitivity figures\nAcceptance: the largest per-interval angle gap (≤ 1e-3 rad) and the largest angular momentum relative to the largest single body's (≤ 1e-3); kept (True) and rejected (False) results are both drawn. The torso drift is the torso orientation the collocated tail motion really produces (integrated through h = 0) against the collocation's: the accuracy of the tracked angles themselves. Sensitivity (never a reason to drop a result): the open-loop replay's angle gap and its tracking error relative to the optimum. Mesh refinement: relative change of the tracking error when the sampled targets are re-solved on a grid twice as fine."),
    ("code", '''display(f.validation)
from tailmorph.trajopt.status import CONVERGED, VALIDATION_FAILED
ok = results[results.status.isin([*CONVERGED, VALIDATION_FAILED])]  # converged, whether kept or rejected
fig, axes = plt.subplots(1, 4, figsize=(20, 4), constrained_layout=True)
sns.stripplot(data=ok, x="config", y="max_local_angle_error", hue="success", ax=axes[0]); axes[0].set(yscale="log", ylabel="per-interval angle gap [rad]")
axes[0].axhline(1e-3, color="k", ls=":")
sns.stripplot(data=ok, x="config", y="relative_angular_momentum", hue="success", ax=axes[1]); axes[1].set(yscale="log", ylabel="|h| / largest body |h|")
axes[1].axhline(1e-3, color="k", ls=":")
sns.stripplot(data=ok, x="config", y="max_torso_drift", hue="success", ax=axes[2]); axes[2].set(yscale="log", ylabel="torso drift implied by the tail [rad]")
axes[2].axhline(1e-3, color="k", ls=":")
sns.stripplot(data=ok, x="config", y="max_angle_error", hue="success", ax=axes[3]); axes[3].set(yscale="log", ylabel="open-loop angle gap [rad] (sensitivity)")
for ax in axes: ax.tick_params(axis="x", rotation=60)
fig.savefig(out / "study_validation.png", dpi=120)
refined = results[results.refine_status.notna()][["config", "target", "cost", "refine_cost", "refine_relative_change", "refine_status"]]
display(Markdown("**Mesh refinement** (re-solved on dt/2 from the interpolated solution):")); display(refined)'''),
    ("md", "## 6. What each start kind wins\nPer configuration: how often each start kind converged, how often it gave the kept answer (ties within 1e-6 relative count for every kind that reached them), and its median time."),
    ("code", '''best = results.set_index(["config", "target"])["cost"]
st = starts.copy()
st["best_cost"] = [best.get((c, t), np.nan) for c, t in zip(st.config, st.target)]
st["reached_best"] = st.success & (np.abs(st.cost - st.best_cost) <= 1e-6 * np.abs(st.best_cost))
wins = st.groupby(["config", "kind"]).agg(tried=("target", "size"), converged=("success", "sum"),
                                           reached_best=("reached_best", "sum"), kept=("is_best", "sum"),
                                           median_seconds=("seconds", "median")).reset_index()
display(wins)'''),
    ("md", "## 7. Monotonicity\nn + 1 equal links can imitate n, and variable lengths can take the uniform ones, so each should do at least as well (1e-4 relative slack). Violations are local optima of the independent starts."),
    ("code", '''wide = results[results.success].pivot_table(index="target", columns="config", values="cost")
rows = []
for n in sorted(results.n_links.unique()):
    for a, b in ((f"uniform-{n}", f"uniform-{n + 1}"), (f"uniform-{n}", f"variable-{n}")):
        if a in wide and b in wide:
            both = wide[[a, b]].dropna()
            rows.append(dict(smaller=a, larger=b, pairs=len(both), violations=int((both[b] > both[a] * (1 + 1e-4)).sum())))
display(pd.DataFrame(rows))'''),
])

SENSITIVITY = nb([
    ("md", "# Sensitivity of the findings to the parameters the study does not state\nThe study gives neither the torque-rate limit R nor the total-effort limit E, nor its collision geometry, nor how its Fourier targets were drawn (only their bounds), and tailmorph chose them (`docs/model.md`). A small subset is re-solved with each changed in turn; a finding is **robust** when it holds in every variant."),
    ("params", '''# Parameters (papermill injects values below this cell)
sens_dir = "reports/sensitivity"         # folder with one store per variant (tailmorph sensitivity --out)
study = "sensitivity"                    # the sensitivity study (TOML path or shipped name)
out_dir = "reports"
'''),
    ("code", SETUP),
    ("code", '''from tailmorph.stats.sensitivity import compare_variants, load_sensitivity, robustness
s = load_sensitivity(study)
stores = {v.name: s.store_path(sens_dir, v.name) for v in s.variants}
table = compare_variants(stores, s)
display(Markdown(f"**{len(table)} of {len(s.variants)} variants** stored in `{sens_dir}`; base: "
                 f"{', '.join(c.name for c in s.base.configurations)} on {len(s.base.targets)} targets, starts {', '.join(s.base.starts)}."))
display(table)'''),
    ("md", "## Which findings hold in every variant"),
    ("code", '''rob = robustness(table)
display(rob)'''),
    ("headline", '''display(Markdown(f"**{int((rob.holds_in == rob.of).sum())} of {len(rob)} findings** hold in every stored variant "
                 f"({len(table)} of {len(s.variants)} variants stored)." if len(rob) else "No variant is stored yet."))'''),
    ("code", '''for _, r in rob.iterrows():
    display(Markdown(f"- **{r.finding}**: holds in {r.holds_in} of {r.of} variants — {r.verdict}"))'''),
    ("code", '''fig, axes = plt.subplots(1, 2, figsize=(14, 4.5), constrained_layout=True)
sns.barplot(data=table, x="variant", y="gain_links_pct", hue="factor", dodge=False, ax=axes[0], legend=False)
axes[0].set(ylabel="mean tracking error, longest uniform vs 1 link [%]")
sns.barplot(data=table, x="variant", y="gain_variable_pct", hue="factor", dodge=False, ax=axes[1])
axes[1].set(ylabel="variable vs uniform at the largest n [%]")
axes[1].legend(fontsize=7)
for ax in axes: ax.tick_params(axis="x", rotation=60); ax.axhline(0, color="k", lw=0.8)
fig.savefig(out / "sensitivity_gains.png", dpi=120)'''),
])

if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    for name, book in {"targets": TARGETS, "uniform_links": UNIFORM, "variable_lengths": VARIABLE,
                       "specimens": SPECIMENS, "predict": PREDICT, "study": STUDY, "sensitivity": SENSITIVITY}.items():
        nbf.write(book, OUT / f"{name}.ipynb")
        print("wrote", OUT / f"{name}.ipynb")
