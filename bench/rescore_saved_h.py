#!/usr/bin/env python3
"""segment() and the Rand index on the H saved by bench/save_fold_h.py: the chosen-on figure
(seeds 0, 1, 2 and their mean) and the untouched one, with the segment counts and the categories
outside 1.3x the humans' mean, as bench/run_learning_cv.py prints them (same numbers, without
loading features or models). Segmentation options as NAME=VALUE; ADDON=dir picks the module.
usage: bench/rescore_saved_h.py [NAME=VALUE ...] [--seeds 0,1,2] [--no-u] [--per FILE]"""
import os, sys, time, pickle, numpy as np
sys.path.insert(0, os.environ.get("ADDON", os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon")))
from meshseg import _native
from meshseg.segmentation import Segmenter
from meshseg.cli_options import option_values
args = sys.argv[1:]
seeds = [0, 1, 2]; do_u = True; per = None; opts = []
i = 0
while i < len(args):
    a = args[i]
    if a == "--seeds": seeds = [int(s) for s in args[i + 1].split(",")]; i += 2; continue
    if a == "--no-u": do_u = False; i += 1; continue
    if a == "--per": per = args[i + 1]; i += 2; continue
    opts.append(a); i += 1
opts = option_values(opts)
D = pickle.load(open("/tmp/segbands/data.pkl", "rb"))
def run(key):
    m = D["models"][key[1]]
    t = time.process_time()
    r = Segmenter(m["V"], m["F"], H=D["H"][key]).segment(**opts)
    dt = time.process_time() - t
    s = dict(_native.evaluate_segmentation(m["V"], m["F"], r.face_labels, m["truths"]))
    return (key[1], m["cat"], s["rand_index_error"], r.num_segments, dt, [len(np.unique(x)) for x in m["truths"]])
def summary(rows):
    cats = {}
    for r in rows: cats.setdefault(r[1], []).append(r)
    ratios = {c: np.mean([r[3] for r in v]) / np.mean([np.mean(r[5]) for r in v]) for c, v in cats.items()}
    out = sorted(c for c, q in ratios.items() if not 1 / 1.3 <= q <= 1.3)
    return np.mean([r[3] for r in rows]), len(out), "  ".join(
        f"{c} {np.mean([r[3] for r in v]):.1f}/{np.mean([np.mean(r[5]) for r in v]):.1f}" for c, v in sorted(cats.items()))
allrows = []; per_seed = []; cpu = []
keys = sorted(k for k in D["H"] if k[0] in seeds)
for s in seeds:
    rows = [run(k) for k in keys if k[0] == s]
    per_seed.append(100 * np.mean([r[2] for r in rows])); allrows += rows
cpu += [r[4] for r in allrows]
seg, outn, cat = summary(allrows)
print(f"{opts} chosen-on {' / '.join(f'{v:.2f}' for v in per_seed)} mean {np.mean(per_seed):.2f}  seg {seg:.1f} outside {outn}")
print("  co: " + cat)
urows = []
if do_u:
    urows = [run(k) for k in sorted(k for k in D["H"] if k[0] == "u")]
    useg, uout, ucat = summary(urows)
    print(f"  untouched {100 * np.mean([r[2] for r in urows]):.2f}  seg {useg:.1f} outside {uout}")
    print("  u: " + ucat)
    cpu += [r[4] for r in urows]
print(f"  median segment() CPU {np.median(cpu):.3f} s")
if per:
    with open(per, "w") as f:
        for tag, rs in (("co", allrows), ("u", urows)):
            for r in rs: f.write(f"{tag}\t{r[0]}\t{r[1]}\t{r[2]:.5f}\t{r[3]}\t{np.mean(r[5]):.1f}\n")
