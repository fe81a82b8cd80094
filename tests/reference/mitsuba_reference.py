"""Renders the reference scenes of tests/render/MitsubaReferenceTest.cpp with Mitsuba 3.

Usage: python mitsuba_reference.py JOB.json

The job names the scene's parts in the units the test used for Vitreo (millimetres): PLY
meshes with their diffuse albedos, a disc lamp (a Lambertian area light facing down its
axis), an optional homogeneous gel filling the first mesh (a closed sphere), an optional
heterogeneous gel on a grid with a directional light, and a pinhole camera. It writes the
image as raw float32 RGB, rows from the top, to the job's "out" file: radiance, like Vitreo's
linear images. Paths end after one scattering event or surface (max_depth 2), the light
transport that Vitreo computes.
"""

import json
import sys

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")
T = mi.ScalarTransform4f


def rgb(value):
    return {"type": "rgb", "value": list(value)}


def main(job_path):
    job = json.load(open(job_path))
    cam = job["camera"]
    scene = {"type": "scene"}
    sensor = {
        "type": "perspective",
        "fov": cam["fov_deg"],
        "fov_axis": "y",
        "to_world": T().look_at(origin=cam["eye"], target=cam["target"], up=cam["up"]),
        "film": {
            "type": "hdrfilm",
            "width": cam["width"],
            "height": cam["height"],
            "rfilter": {"type": "box"},
            "pixel_format": "rgb",
        },
        "sampler": {"type": "independent", "sample_count": job["spp"], "seed": 7},
    }
    gel = job.get("gel")
    if gel:
        scene["gel"] = {
            "type": "homogeneous",
            "albedo": rgb([gel["albedo"]] * 3),
            "sigma_t": gel["sigma_t"],
            "phase": {"type": "hg", "g": gel["g"]},
        }
        sensor["medium"] = {"type": "ref", "id": "gel"}
    grid = job.get("grid")
    if grid:
        # Density on voxel centres, spanning the box [lo, hi] (Mitsuba's grid covers its
        # to_world unit cube with the voxels' centres at (i + 0.5) / n).
        data = np.fromfile(grid["file"], dtype=np.float32).reshape(grid["dims"][::-1])
        lo, hi = np.array(grid["lo"]), np.array(grid["hi"])
        box = T().translate(lo.tolist()) @ T().scale((hi - lo).tolist())
        scene["grid_gel"] = {
            "type": "heterogeneous",
            "albedo": grid["albedo"],
            "sigma_t": {
                "type": "gridvolume",
                "grid": mi.VolumeGrid(data[..., np.newaxis]),
                "to_world": box,
                "filter_type": "trilinear",
            },
            "scale": grid["sigma_t"],
            "phase": {"type": "isotropic"},
        }
        scene["grid_box"] = {
            "type": "cube",
            "to_world": box @ T().translate([0.5, 0.5, 0.5]) @ T().scale([0.5, 0.5, 0.5]),
            "bsdf": {"type": "null"},
            "interior": {"type": "ref", "id": "grid_gel"},
        }
    scene["sensor"] = sensor
    for k, shape in enumerate(job.get("meshes", [])):
        s = {
            "type": "ply",
            "filename": shape["ply"],
            "face_normals": False,
            "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": rgb(shape["albedo"])}},
        }
        if gel:
            # The first mesh is the closed globe that holds the gel; the others lie inside it.
            s["interior" if k == 0 else "exterior"] = {"type": "ref", "id": "gel"}
        scene["mesh%d" % k] = s
    lamp = job.get("disc_lamp")
    if lamp:
        # The unit disk faces +z: look_at turns +z along the lamp's axis; scaled to the lamp's
        # radius, placed at its position.
        axis = np.array(lamp["direction"], dtype=float)
        axis /= np.linalg.norm(axis)
        to_world = T().look_at(origin=lamp["position"], target=(np.array(lamp["position"]) + axis).tolist(),
                               up=[0, 1, 0] if abs(axis[1]) < 0.9 else [1, 0, 0])
        light = {
            "type": "disk",
            "to_world": to_world @ T().scale([lamp["radius"], lamp["radius"], 1]),
            "emitter": {"type": "area", "radiance": rgb([lamp["radiance"]] * 3)},
        }
        if gel:
            light["exterior"] = {"type": "ref", "id": "gel"}
        scene["lamp"] = light
    sun = job.get("sun")
    if sun:
        scene["sun"] = {"type": "directional", "direction": [-c for c in sun["to_light"]],
                        "irradiance": rgb([sun["irradiance"]] * 3)}
    # max_depth 2 by default; a larger one gives the multiple scattering Vitreo leaves out.
    depth = job.get("max_depth", 2)
    integrator = {"type": "volpath", "max_depth": depth} if (gel or grid or depth != 2) else {"type": "direct"}
    scene["integrator"] = integrator
    image = np.array(mi.render(mi.load_dict(scene)), dtype=np.float32)[..., :3]
    image.tofile(job["out"])


if __name__ == "__main__":
    main(sys.argv[1])
