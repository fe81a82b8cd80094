#!/usr/bin/env python3
"""Reference values for vitreo's image metrics from independent implementations.

usage: flip_reference.py PAIRS.json OUT.json

PAIRS.json lists {"name", "reference", "test"} PNG pairs (8-bit RGB). For each pair OUT.json
gets the mean LDR-FLIP of NVIDIA's flip-evaluator (flip_evaluator.evaluate(ref, test, "LDR"),
its default 67 pixels per degree), the SSIM of scikit-image (structural_similarity with
gaussian_weights=True, sigma=1.5, use_sample_covariance=False, data_range=1, averaged over R, G
and B) and the FLIP error map, written beside OUT.json as NAME.flip.f32 (float32, row-major).
The versions used are recorded in OUT.json.
"""
import json
import os
import sys

import flip_evaluator
import numpy as np
import skimage
from skimage.io import imread
from skimage.metrics import structural_similarity

from importlib.metadata import version


def rgb(path):
    image = imread(path)
    if image.ndim == 2:
        image = np.stack([image] * 3, axis=2)
    return image[..., :3].astype(np.float32) / 255.0


def main(pairs_path, out_path):
    pairs = json.load(open(pairs_path))
    out_dir = os.path.dirname(os.path.abspath(out_path))
    rows = []
    for pair in pairs:
        ref, test = rgb(pair["reference"]), rgb(pair["test"])
        error_map, mean, _ = flip_evaluator.evaluate(ref, test, "LDR", applyMagma=False)
        error_map = np.asarray(error_map, dtype=np.float32).reshape(ref.shape[0], ref.shape[1])
        map_file = os.path.join(out_dir, pair["name"] + ".flip.f32")
        error_map.tofile(map_file)
        ssim = np.mean([
            structural_similarity(ref[..., c], test[..., c], gaussian_weights=True, sigma=1.5,
                                  use_sample_covariance=False, data_range=1.0)
            for c in range(3)
        ])
        rows.append({"name": pair["name"], "flip": float(mean), "ssim": float(ssim),
                     "flip_map": map_file, "width": int(ref.shape[1]),
                     "height": int(ref.shape[0])})
    json.dump({"flip_evaluator": version("flip-evaluator"), "scikit_image": skimage.__version__,
               "numpy": np.__version__, "pairs": rows}, open(out_path, "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
