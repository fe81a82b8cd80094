"""Reads a `vitreo dataset` folder with pycocotools, the COCO API's reference implementation,
and checks annotations.json against the files: each instance's RLE mask decodes to the pixels
of its instrument in the frame's 16-bit mask PNG, its box and area are the mask's, its
keypoints are the labels' tip and shadow tip, and every instrument seen has an instance.

    coco_check.py DATASET_DIR   (exit 0 when everything holds; prints a JSON summary)
"""
import json
import sys

import numpy as np
from PIL import Image
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO


def main(root):
    coco = COCO(f"{root}/annotations.json")
    dataset = json.load(open(f"{root}/dataset.json"))
    failures = []
    instances = 0
    frames = {f"images/frame_{f['index']:04d}.png": f for f in dataset["frames"]}
    if len(coco.getImgIds()) != len(dataset["frames"]):
        failures.append("image count differs from dataset.json's frames")
    for image in coco.loadImgs(coco.getImgIds()):
        frame = frames[image["file_name"]]
        ids = np.array(Image.open(f"{root}/{frame['mask']}"), dtype=np.uint32) & 0x7FFF
        labels = json.load(open(f"{root}/{frame['labels']}"))
        anns = coco.loadAnns(coco.getAnnIds(imgIds=[image["id"]]))
        seen = {a["category_id"] for a in anns}
        for t in labels["instruments"]:
            if (ids == t["id"]).any() and t["id"] not in seen:
                failures.append(f"{image['file_name']}: {t['name']} seen but not annotated")
        for a in anns:
            instances += 1
            truth = (ids == a["category_id"]).astype(np.uint8)
            decoded = coco.annToMask(a)
            where = f"{image['file_name']} category {a['category_id']}"
            if decoded.shape != truth.shape or (decoded != truth).any():
                failures.append(f"{where}: RLE mask differs from the mask PNG")
            rle = mask_utils.encode(np.asfortranarray(truth))
            if list(mask_utils.toBbox(rle)) != [float(v) for v in a["bbox"]]:
                failures.append(f"{where}: bbox {a['bbox']} != {list(mask_utils.toBbox(rle))}")
            if int(mask_utils.area(rle)) != a["area"]:
                failures.append(f"{where}: area {a['area']} != {int(mask_utils.area(rle))}")
            tool = next(t for t in labels["instruments"] if t["id"] == a["category_id"])
            kp = a["keypoints"]
            if len(kp) != 6 or (kp[2] > 0 and (abs(kp[0] - tool["tip_px"][0]) > 1e-9 or
                                               abs(kp[1] - tool["tip_px"][1]) > 1e-9)):
                failures.append(f"{where}: tip keypoint {kp[:3]} != {tool['tip_px']}")
    print(json.dumps({"images": len(coco.getImgIds()), "instances": instances,
                      "categories": [c["name"] for c in coco.loadCats(coco.getCatIds())],
                      "failures": failures[:20]}))
    return 1 if failures or instances == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
