"""The dolphin's per-vertebra prediction (3 targets) beside the same series lumped into 4 links
(predict --links 4 --min-link-length 0.15, same targets, grid and starts), paired by tailmorph.predict.lumped.

Run here after `xz -dk dolphin_pv22.sqlite.xz dolphin_links4.sqlite.xz`; its output is compare.txt.
"""
import json
from tailmorph.campaign import load
from tailmorph.predict.lumped import compare_with_lumped, in_words

pv, k4 = load("dolphin_pv22.sqlite"), load("dolphin_links4.sqlite")
rec = compare_with_lumped(pv, k4, [("SMNS 45653", "specimen-SMNS_45653-pv22", "specimen-SMNS_45653-k4")])
print(json.dumps(rec, indent=1))
print(in_words(rec[0], 4))
print(k4[["config", "target", "status", "cost"]].to_string())
