"""Probe helper (eighth session, 2026-12-17): summarise FATROP iteration logs (barrier phases, regularised steps).

``python benchmarks/probes/fatrop/fatrop_warm_loginfo.py LOGDIR`` reads ``LOGDIR/*.log`` (FATROP's
iteration output written by ``fatrop_probe.py``); its output is
``benchmarks/runs/2026-12-17/session8/fatrop_warm_logsummary.txt`` (the logs themselves were not kept).
"""
import re, sys, glob, os
for f in sorted(glob.glob(sys.argv[1] + "/*.log")):
    its = [ln.split() for ln in open(f) if re.match(r"^\s*\d+\s+[-0-9.e+]+\s", ln)]
    mus = []
    for r in its:
        if not mus or mus[-1][0] != r[4]: mus.append([r[4], 0])
        mus[-1][1] += 1
    reg = sum(1 for r in its if r[6] != "-")
    full = sum(1 for r in its if float(r[8][:-1] if r[8][-1].isalpha() else r[8]) == 1.0)
    print(os.path.basename(f), "iters", len(its) - 1, "mu phases", " ".join(f"{m}:{c}" for m, c in mus),
          f"regularised {reg}/{len(its)} ({100*reg/max(len(its),1):.0f}%)", f"alpha_pr=1 {full}", "last", " ".join(its[-1][:4]) if its else "")
