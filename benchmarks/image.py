"""IMAGE: the reference solution against the sim's truth on 50 seeds.

Each seed's hidden material (projects/image/scenes.py): a camera knocked a few cm and a
degree or two from the workcell file's, two calibration pictures of marks (on the table and
on a board 10 cm up), and five pictures of the vision workcell's blocks at random poses. The
reference (projects/image/reference/solution.py, numpy only) finds the blocks, calibrates
the camera by the DLT from the marks its own blobs find, and puts every block on the table;
the figures are the distance of each block's centre from the truth (world.block_states())
and, for the elongated blocks, the error of its axis, with the grade. For contrast: the same
centroids through the true (knocked) camera, which leaves only the silhouette's own error,
and through the workcell file's nominal camera, which is what skipping calibration costs.

Target: every centre within 0.2 cm and every bar's axis within 2 degrees on every seed. The
pictures' pixels set a floor under both: a block lying square to the pixel grid gains or loses
a whole column of pixels along an edge (its centroid moves by up to half a pixel, 0.11 cm at
IMAGE's 480 x 360), and a bar a few degrees off the grid shows a staircase (its axis turns by
up to about 1.5 degrees). The true camera's column shows that floor, with no calibration error at all.

    python benchmarks/image.py [--seeds 50]
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.grading.report import load_submission
from rhino_gym.projects.image import checker
from rhino_gym.projects.image.scenes import material

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "image.json"


def spread(values: list[float], digits: int = 3) -> dict:
    return {"max": round(float(np.max(values)), digits), "median": round(float(np.median(values)), digits)}


def run(seeds: int) -> dict:
    reference = load_submission(REPO / "projects/image/reference/solution.py")
    positions, true_camera, nominal_camera, scores = [], [], [], []
    yaws: dict[str, list[float]] = {"bar": [], "plate": []}
    pixel = {"area_relative": [], "centroid_px": [], "angle_deg": []}
    start = time.monotonic()
    for seed in range(seeds):
        found = material(seed)
        call = checker.Caller(reference)
        seeings = [checker.see(call, picture) for picture in found.pictures]
        table = checker.locate(call, found, seeings)
        for placed in table.placed:
            block = placed.block
            truth = np.array(block.position)
            positions.append(float(np.linalg.norm(placed.position - truth)))
            for camera, out in ((found.pinhole, true_camera), (found.nominal_pinhole, nominal_camera)):
                seen = camera.pixel_to_plane(placed.pixel, block.centre_height)
                out.append(float(np.linalg.norm(seen - truth)))
            if block.elongated:
                yaws[block.name].append(abs(math.degrees(checker._line_difference(placed.yaw, block.yaw))))
        for seeing in seeings:
            for k, block in enumerate(seeing.picture.blocks):
                blob = seeing.blob_of(k)
                pixel["area_relative"].append(abs(blob.area - block.area) / block.area)
                pixel["centroid_px"].append(float(np.linalg.norm(blob.centroid - block.centroid)))
                if block.elongated:
                    off = checker._line_difference(blob.angle, block.angle)
                    pixel["angle_deg"].append(abs(math.degrees(off)))
        scores.append(checker.check(reference, seed).score)
    worst_bar = max(yaws["bar"])
    result = {
        "seeds": seeds,
        "blocks": len(positions),
        "full_marks": sum(s == 10 for s in scores),
        "centre_error_cm": spread(positions),
        "bar_axis_error_deg": spread(yaws["bar"], 2),
        "plate_axis_error_deg": spread(yaws["plate"], 2),
        "through_the_true_camera_cm": spread(true_camera),
        "through_the_nominal_camera_cm": spread(nominal_camera, 2),
        "pixels_against_rhino_gym_vision": {
            "area_relative": spread(pixel["area_relative"], 6),
            "centroid_px": spread(pixel["centroid_px"], 9),
            "angle_deg": spread(pixel["angle_deg"], 9),
        },
        "grading_tolerances": {"centre_cm": checker.POSITION_CM,
                               "bar_axis_deg": checker.YAW_DEGREES},
        "centres_within_0.2_cm": f"{sum(e <= 0.2 for e in positions)} of {len(positions)}",
        "bars_within_2_deg": f"{sum(e <= 2.0 for e in yaws['bar'])} of {len(yaws['bar'])}",
        "target": "every centre within 0.2 cm and every bar's axis within 2 degrees on every seed",
        "target_met": max(positions) <= 0.2 and worst_bar <= 2.0,
        "wall_seconds": round(time.monotonic() - start, 2),
    }
    print(f"IMAGE reference on {seeds} seeds ({len(positions)} blocks): {result['full_marks']} full marks")
    print(f"  centre error on the table: max {result['centre_error_cm']['max']} cm, "
          f"median {result['centre_error_cm']['median']} cm")
    print(f"  bar axis error: max {result['bar_axis_error_deg']['max']} deg, "
          f"median {result['bar_axis_error_deg']['median']} deg")
    print(f"  plate axis error: max {result['plate_axis_error_deg']['max']} deg, "
          f"median {result['plate_axis_error_deg']['median']} deg")
    print(f"  same centroids, true camera: max {result['through_the_true_camera_cm']['max']} cm; "
          f"nominal camera: median {result['through_the_nominal_camera_cm']['median']} cm, "
          f"max {result['through_the_nominal_camera_cm']['max']} cm")
    print(f"  within the target: {result['centres_within_0.2_cm']} centres, "
          f"{result['bars_within_2_deg']} bars; target met: {result['target_met']}")
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    args = parser.parse_args()
    result = run(args.seeds)
    if args.seeds == 50:
        write_results(result, OUT)
    else:
        print(result)


if __name__ == "__main__":
    main()
