#!/usr/bin/python3
"""Renders of the current segmentation of five internal test models (human,
hand, plier, armadillo, fourleg: models the pipeline was never chosen on), next to the first
human segmentation, with meshseg's preview renderer (bench/skeleton_render.py). Writes
bench/renders/<category>_<id>.png (ours, human; front view, then side view; the plier from the top, then the front).

    bench/renders/make_renders.py [--model MODEL.json] [--out DIR]

--model: boundary model (default: the shipped one, trained on all 114 shared models, these
included; run_learning_cv.py --internal-test --model-dir D leaves D/internal95_T50.json, which
never saw them).
"""

import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from skeleton_render import montage, render  # noqa: E402
from run_learning_cv import DATA  # noqa: E402

from meshseg.learning import princeton_models, read_labels  # noqa: E402
from meshseg.mesh import load_mesh  # noqa: E402
from meshseg.model import load_model  # noqa: E402
from meshseg.preview import write_png  # noqa: E402
from meshseg.segmentation import Segmenter  # noqa: E402

MODELS = {6: "human", 186: "hand", 206: "plier", 286: "armadillo", 386: "fourleg"}
VIEWS = {206: ("top", "front")}  # the plier lies in the x-z plane


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=None)
    ap.add_argument("--out", default=HERE)
    ap.add_argument("--size", type=int, default=260)
    args = ap.parse_args()
    boundary_model = load_model(args.model)
    os.makedirs(args.out, exist_ok=True)
    for m in princeton_models(DATA):
        if m.model_id not in MODELS:
            continue
        mesh = load_mesh(m.mesh_path)
        result = Segmenter(mesh.V, mesh.F, model=boundary_model).segment()
        human = read_labels(m.seg_paths[0], mesh.num_faces)
        human = np.unique(human, return_inverse=True)[1].astype(np.int32)
        images = [render(mesh.V, mesh.F, np.asarray(labels), view=view, size=args.size)
                  for view in VIEWS.get(m.model_id, ("front", "side")) for labels in (result.face_labels, human)]
        path = os.path.join(args.out, f"{MODELS[m.model_id]}_{m.model_id}.png")
        write_png(path, montage(images, 4))
        print(f"{path}: ours {result.num_segments} segments, human {human.max() + 1} "
              f"({os.path.getsize(path) // 1024} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
