#!/usr/bin/env python3
"""Draws a frame's labels over it: the instruments' mask tinted, the lamp's shadow (visibility
below one half on the retina) tinted and outlined, the tips (circles) and their shadows' tips
(crosses) where the labels put them. Needs Pillow and NumPy.

    tools/overlay_labels.py OUT_DIR FRAME_STEM RESULT.png
    e.g. tools/overlay_labels.py out frame_0030 overlay.png   (after render --labels)
"""
import json
import sys

import numpy as np
from PIL import Image, ImageDraw

TINTS = [(0, 220, 255), (255, 60, 200), (120, 255, 80), (255, 160, 0)]


def main(out_dir, stem, result):
    frame = np.array(Image.open(f"{out_dir}/{stem}.png").convert("RGB"), dtype=np.float32)
    labels = json.load(open(f"{out_dir}/labels/{stem}.json"))
    ids = np.array(Image.open(f"{out_dir}/labels/{stem}_mask.png"), dtype=np.uint32) & 0x7FFF
    shadow = np.array(Image.open(f"{out_dir}/labels/{stem}_shadow.png"), dtype=np.float32) / 65535
    retina = labels["mask_ids"]["retina"]
    dark = (ids == retina) & (shadow < 0.5)
    out = frame.copy()
    out[dark] = 0.55 * out[dark] + 0.45 * np.array([255, 230, 0])
    edge = dark & ~(np.roll(dark, 1, 0) & np.roll(dark, -1, 0) & np.roll(dark, 1, 1) &
                    np.roll(dark, -1, 1))
    out[edge] = [255, 230, 0]
    for k, tool in enumerate(labels["instruments"]):
        tint = np.array(TINTS[k % len(TINTS)], dtype=np.float32)
        m = ids == tool["id"]
        out[m] = 0.5 * out[m] + 0.5 * tint
    image = Image.fromarray(np.clip(out, 0, 255).astype(np.uint8))
    draw = ImageDraw.Draw(image)
    for k, tool in enumerate(labels["instruments"]):
        tint = TINTS[k % len(TINTS)]
        u, v = tool["tip_px"]
        draw.ellipse([u - 5, v - 5, u + 5, v + 5], outline=tint, width=2)
        if tool["shadow_tip_px"]:
            u, v = tool["shadow_tip_px"]
            draw.line([u - 6, v, u + 6, v], fill=(255, 255, 255), width=2)
            draw.line([u, v - 6, u, v + 6], fill=(255, 255, 255), width=2)
    image.save(result)


if __name__ == "__main__":
    main(*sys.argv[1:4])
