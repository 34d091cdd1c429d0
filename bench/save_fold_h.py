#!/usr/bin/env python3
"""H of every chosen-on held-out model (partition seeds 0, 1, 2; H from the fold model that did
not see it) and of the 19 untouched models (internal95_T50.json), exactly as
bench/run_learning_cv.py --internal-test computes them, saved for bench/rescore_saved_h.py.
Needs the fold models in /tmp/gen-models and the feature cache /tmp/gen-cache.
usage: bench/save_fold_h.py   (writes /tmp/segbands/data.pkl)"""
import os, sys, pickle, numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__))); sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))
import run_learning_cv as R
from meshseg.learning import princeton_models, read_labels, training_set
from meshseg.model import load_model
from meshseg.mesh import load_mesh
models = princeton_models(R.DATA)
cats = R.read_categories(R.DATA)
unt = R.internal_test_ids()
X, p, ranges, _ = training_set(models, "/tmp/gen-cache", progress=False)
out = {"models": {}, "H": {}}
for m, (a, b) in zip(models, ranges):
    mesh = load_mesh(m.mesh_path)
    out["models"][m.model_id] = dict(V=mesh.V, F=mesh.F, cat=cats.get(m.model_id, "?"),
        truths=[read_labels(s, mesh.num_faces) for s in m.seg_paths])
for seed in (0, 1, 2):
    pos = R.fold_of_model(R.DATA, seed, unt)
    for k in sorted(set(pos.values())):
        tag = f"_seed{seed}" if seed else ""
        bm = load_model(f"/tmp/gen-models/fold{k}_T50{tag}_internal.json", {})
        for m, (a, b) in zip(models, ranges):
            if pos.get(m.model_id) == k:
                out["H"][(seed, m.model_id)] = bm.evaluate(np.ascontiguousarray(X[a:b]))
bm = load_model("/tmp/gen-models/internal95_T50.json", {})
for m, (a, b) in zip(models, ranges):
    if m.model_id in unt:
        out["H"][("u", m.model_id)] = bm.evaluate(np.ascontiguousarray(X[a:b]))
os.makedirs("/tmp/segbands", exist_ok=True)
pickle.dump(out, open("/tmp/segbands/data.pkl", "wb"))
print(len(out["H"]))
