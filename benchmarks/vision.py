"""The chapter 8 vision library (numpy only) against scikit-image and OpenCV, on the same images.

Images: synthetic overhead pictures of random blocks (rhino_gym.vision.synthetic)
at the workcell camera's 160 x 120 and at 640 x 480, grey for thresholding and
thresholded for the rest; plus a worst case for labeling, 640 x 480 of 50%
random pixels (tens of thousands of runs and regions). For each task the best
of `repeats` runs (ms) of ours, scikit-image's and OpenCV's call, and whether
the three answers agree (same binarisation, same labels up to numbering, same
moments to 1e-9, same shrink/swell). OpenCV runs on one thread, like the
others; it is compiled C++ and faster, as expected, and reported as it comes.

    python benchmarks/vision.py [--repeats 30] [--figures]

--figures also redraws the pictures of docs/vision.md (docs/vision_*.png) from the
simulator's own overhead picture of the vision workcell (make_figures, overhead_picture).
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path
from typing import Callable

import numpy as np

from _results import write_results
from rhino_gym.vision import (
    bounding_boxes, histogram_threshold, label_regions, region_properties, run_length_decode, run_length_encode,
    shrink, swell, synthetic_scene, threshold,
)

RESULTS = Path(__file__).parent / "results" / "vision.json"
DOCS = Path(__file__).resolve().parents[1] / "docs"
SIZES = ((120, 160), (480, 640))
SQUARE = np.ones((3, 3), np.uint8)


def best_ms(call: Callable[[], object], repeats: int) -> float:
    call()  # warm up (imports, caches)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1e3 * min(times)


def same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    if not np.array_equal(a == 0, b == 0):
        return False
    pairs = np.unique(np.stack([a[a > 0], b[a > 0]]), axis=1)
    return len(np.unique(pairs[0])) == pairs.shape[1] == len(np.unique(pairs[1]))


def scene_for(shape: tuple[int, int], seed: int = 0):
    """A synthetic picture with about one block per 2,400 pixels (8 at 160 x 120)."""
    return synthetic_scene(shape, count=max(1, shape[0] * shape[1] // 2400), seed=seed)


def tasks(grey: np.ndarray, binary: np.ndarray) -> dict[str, dict[str, Callable[[], object]]]:
    """Each task as three calls on the same image: ours, scikit-image's, OpenCV's (None: none)."""
    import cv2
    from skimage.filters import threshold_otsu
    from skimage.measure import label, regionprops
    from skimage.morphology import dilation, erosion

    labels, _ = label_regions(binary, 8)
    boxes = bounding_boxes(labels)  # in our numbering (OpenCV numbers its regions otherwise)
    mask = binary.astype(np.uint8)

    def skimage_properties():
        return [(r.area, r.centroid, r.moments_central, r.orientation) for r in regionprops(labels)]

    def opencv_properties():
        # per region, on its bounding box as OpenCV users do (the boxes are given)
        return [cv2.moments((labels[r0:r1, c0:c1] == k).astype(np.uint8), binaryImage=True)
                for k, (r0, c0, r1, c1) in enumerate(boxes, start=1)]

    return {
        "threshold": {
            "ours": lambda: threshold(grey, histogram_threshold(grey), dark_objects=True),
            "skimage": lambda: grey <= threshold_otsu(grey),
            "opencv": lambda: cv2.threshold(grey, 0, 1, cv2.THRESH_BINARY_INV + cv2.THRESH_OTSU)[1],
        },
        "label4": {
            "ours": lambda: label_regions(binary, 4),
            "skimage": lambda: label(binary, connectivity=1),
            "opencv": lambda: cv2.connectedComponents(mask, connectivity=4),
        },
        "label8": {
            "ours": lambda: label_regions(binary, 8),
            "skimage": lambda: label(binary, connectivity=2),
            "opencv": lambda: cv2.connectedComponents(mask, connectivity=8),
        },
        "rle": {"ours": lambda: run_length_encode(binary), "skimage": None, "opencv": None},
        "properties": {
            "ours": lambda: region_properties(labels),
            "skimage": skimage_properties,
            "opencv": opencv_properties,
        },
        "shrink": {
            "ours": lambda: shrink(binary, 1, 8),
            "skimage": lambda: erosion(binary, SQUARE.astype(bool), mode="constant", cval=0),
            "opencv": lambda: cv2.erode(mask, SQUARE, borderType=cv2.BORDER_CONSTANT, borderValue=0),
        },
        "swell": {
            "ours": lambda: swell(binary, 1, 8),
            "skimage": lambda: dilation(binary, SQUARE.astype(bool), mode="constant", cval=0),
            "opencv": lambda: cv2.dilate(mask, SQUARE, borderType=cv2.BORDER_CONSTANT, borderValue=0),
        },
    }


def agreement(task: str, calls: dict[str, Callable[[], object] | None], binary: np.ndarray) -> bool:
    """Whether ours gives the others' answer (the tests check this more thoroughly)."""
    ours = calls["ours"]()
    others = {name: call() for name, call in calls.items() if name != "ours" and call is not None}
    if task == "threshold":
        return all(np.array_equal(ours, np.asarray(o) > 0) for o in others.values())
    if task.startswith("label"):
        labels, count = ours
        n, cv_labels = others["opencv"]
        return (np.array_equal(labels, others["skimage"]) and count == n - 1
                and same_partition(labels, cv_labels))
    if task == "rle":
        return np.array_equal(run_length_decode(ours, binary.shape), binary)
    if task == "properties":
        sk, cv = others["skimage"], others["opencv"]
        ok = len(ours) == len(sk) == len(cv)
        for k in range(len(ours)):
            mu = sk[k][2]
            ok &= bool(np.allclose([ours.mu20[k], ours.mu11[k], ours.mu02[k]],
                                   [mu[0, 2], mu[1, 1], mu[2, 0]], rtol=1e-9, atol=1e-9))
            ok &= bool(np.allclose(ours.centroid_rc[k], sk[k][1], rtol=1e-12, atol=0))
            ok &= bool(np.allclose([ours.mu20[k], ours.mu11[k], ours.mu02[k]],
                                   [cv[k]["mu20"], cv[k]["mu11"], cv[k]["mu02"]], rtol=1e-9, atol=1e-9))
        return ok
    return all(np.array_equal(ours, np.asarray(o) > 0) for o in others.values())


def run(sizes=SIZES, repeats: int = 30, seed: int = 0, out: Path = RESULTS) -> dict:
    import cv2
    import skimage

    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)  # like numpy and scikit-image here: one core, a like-for-like figure
    try:
        return _run(sizes, repeats, seed, out)
    finally:
        cv2.setNumThreads(threads)


def _run(sizes, repeats: int, seed: int, out: Path) -> dict:
    import cv2
    import skimage

    images: dict[str, dict] = {}
    cases = [(f"{w}x{h}", scene_for((h, w), seed)) for h, w in sizes]
    for name, scene in cases:
        binary = threshold(scene.image, histogram_threshold(scene.image), dark_objects=True)
        row: dict = {"blocks": len(scene.blocks), "object_pixels": int(binary.sum()),
                     "runs": len(run_length_encode(binary)), "regions": label_regions(binary, 8)[1]}
        for task, calls in tasks(scene.image, binary).items():
            row[task] = {f"{who}_ms": (best_ms(call, repeats) if call is not None else None)
                         for who, call in calls.items()}
            row[task]["agrees"] = agreement(task, calls, binary)
        images[name] = row
    # the worst case for labeling: half the pixels on at random
    noise = np.random.default_rng(seed).random((480, 640)) < 0.5
    worst: dict = {"runs": len(run_length_encode(noise)), "regions_8": label_regions(noise, 8)[1]}
    for task in ("label4", "label8", "rle"):
        calls = tasks(noise.astype(np.uint8) * 255, noise)[task]
        worst[task] = {f"{who}_ms": (best_ms(call, max(3, repeats // 3)) if call is not None else None)
                       for who, call in calls.items()}
        worst[task]["agrees"] = agreement(task, calls, noise)
    result = {
        "images": images,
        "noise_640x480_half": worst,
        "repeats": repeats,
        "versions": {"numpy": np.__version__, "scikit-image": skimage.__version__,
                     "opencv": cv2.__version__, "python": platform.python_version()},
        "opencv_threads": cv2.getNumThreads(),
        "note": "best of `repeats` wall-clock runs, ms, one thread each; OpenCV (C++) is expected fastest",
    }
    print_table(result)
    return write_results(result, out)


def print_table(result: dict) -> None:
    def cell(value):
        return f"{value:10.3f}" if value is not None else f"{'-':>10}"

    rows = [(name, row) for name, row in result["images"].items()]
    rows.append(("noise 640x480", result["noise_640x480_half"]))
    print(f"{'image':15}{'task':12}{'ours ms':>10}{'skimage':>10}{'opencv':>10}{'ours/cv':>9}  agrees")
    for name, row in rows:
        for task, times in row.items():
            if not isinstance(times, dict):
                continue
            ratio = (f"{times['ours_ms'] / times['opencv_ms']:8.1f}x" if times["opencv_ms"] else f"{'-':>9}")
            print(f"{name:15}{task:12}{cell(times['ours_ms'])}{cell(times['skimage_ms'])}"
                  f"{cell(times['opencv_ms'])}{ratio}  {times['agrees']}")


# -- the pictures of docs/vision.md -------------------------------------------------------------
ARM_AWAY = (np.pi / 2, -np.pi / 2, np.pi / 2, 0.0, -np.pi / 2)  # base turned 90 deg, folded up


def overhead_picture(workcell: str = "vision", renderer: str = "tiny"):
    """The sim's own overhead picture of a workcell, the arm turned out of the way of the blocks:
    (grey image, the camera's PinholeCamera, the workcell spec)."""
    from rhino_gym.robots import load_robot
    from rhino_gym.sim.world import World
    from rhino_gym.workcells import load_workcell

    world = World(load_robot(), load_workcell(workcell))
    try:
        world.set_arm(np.array(ARM_AWAY))
        return world.overhead_image(renderer), world.camera_model, world.workcell
    finally:
        world.close()


def make_figures(folder: Path = DOCS, seed: int = 4) -> list[Path]:
    """Draw the segmentation pipeline and shrink/swell pictures (PNG) for docs/vision.md from the
    simulator's overhead picture of the vision workcell (TinyRenderer, the arm turned away)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    from rhino_gym.vision import close_, histogram, open_, valley_level

    grey, camera, cell = overhead_picture()
    height, width = grey.shape
    otsu = histogram_threshold(grey)
    valley = histogram_threshold(grey, "valley")
    binary = threshold(grey, otsu, dark_objects=True)
    labels, count = label_regions(binary, 8)
    props = region_properties(labels)
    counts, levels = histogram(grey)
    assert valley == valley_level(counts, levels)
    # which block each region is: the one whose top centre projects into it (else the arm)
    names = {}
    for block in cell.blocks:
        u, v = np.round(camera.project(np.array([*block.position, block.size[2]]))).astype(int)
        if labels[v, u]:
            names[int(labels[v, u])] = block
    # the blocks' part of the picture, for the enlarged label panel
    rows, cols = np.nonzero(np.isin(labels, list(names)))
    v0, v1 = max(rows.min() - 12, 0), min(rows.max() + 13, height)
    u0, u1 = max(cols.min() - 40, 0), min(cols.max() + 41, width)
    middle = props.centroid_uv[[k - 1 for k in names]].mean(axis=0)

    palette = plt.get_cmap("tab10")(np.arange(10))
    colours = ListedColormap(np.vstack([[1, 1, 1, 1], palette[np.arange(count) % 10]]))
    fig = plt.figure(figsize=(12, 8.6))
    grid = fig.add_gridspec(2, 3, height_ratios=(1, 1.45))
    top = [fig.add_subplot(grid[0, i]) for i in range(3)]
    ax = top[0]
    ax.imshow(grey, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
    ax.add_patch(plt.Rectangle((u0 - 0.5, v0 - 0.5), u1 - u0, v1 - v0, fill=False, ec="tab:red",
                               ls="--", lw=1))
    ax.set_title(f"overhead picture, {width} x {height} ({cell.name} workcell)", fontsize=10)
    ax = top[2]
    ax.bar(levels, counts, width=1.0, color="0.4")
    ax.set_yscale("log")
    ax.axvline(otsu, color="tab:red", label=f"Otsu level {otsu}")
    ax.axvline(valley, color="tab:blue", ls="--", label=f"valley level {valley}")
    ax.set_xlim(0, 256)
    ax.set_xlabel("grey level")
    ax.set_ylabel("pixels (log)")
    ax.set_title("histogram: blocks and arm base, table (219),\nwhite off the table (255)",
                 fontsize=10)
    ax.legend(loc="upper center")
    ax = top[1]
    ax.imshow(binary, cmap="gray_r", interpolation="nearest")
    ax.set_title(f"threshold: grey <= {otsu} (dark objects),\n{count} regions, 8-connected",
                 fontsize=10)
    ax = fig.add_subplot(grid[1, :])
    bottom = ax
    ax.imshow(labels[v0:v1, u0:u1], cmap=colours, vmin=0, vmax=count, interpolation="nearest",
              extent=(u0 - 0.5, u1 - 0.5, v1 - 0.5, v0 - 0.5))
    for k in range(count):
        u, v = props.centroid_uv[k]
        if not (u0 <= u < u1 and v0 <= v < v1):
            continue
        phi = props.angle[k]
        half = props.major_axis[k] / 2
        du, dv = half * np.cos(phi), half * np.sin(phi)
        ax.plot([u - du, u + du], [v - dv, v + dv], color="k", lw=1.4)
        short = props.minor_axis[k] / 2
        ax.plot([u + short * np.sin(phi), u - short * np.sin(phi)],
                [v - short * np.cos(phi), v + short * np.cos(phi)], color="k", lw=0.7)
        ax.plot(u, v, "k+", ms=9, mew=1.4)
        block = names.get(k + 1)
        text = (f"{k + 1}: {block.name if block else 'arm'}\n"
                f"{props.area[k]:.0f} px, {np.degrees(phi):+.0f} deg")
        if block is not None:
            x, y = camera.pixel_to_plane(props.centroid_uv[k], z=block.size[2])
            text += f"\n({x:.1f}, {y:.1f}) cm"
        away = props.centroid_uv[k] - middle  # the text away from the other blocks
        away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1 else np.array([-1.0, 0])
        ax.annotate(text, (u, v), xytext=(20 * away[0], -20 * away[1]), textcoords="offset points",
                    fontsize=9, ha="left" if away[0] >= 0 else "right",
                    va="bottom" if away[1] <= 0 else "top",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.6", alpha=0.9))
    ax.set_xlim(u0 - 0.5, u1 - 0.5)
    ax.set_ylim(v1 - 0.5, v0 - 0.5)
    ax.set_title("inside the dashed box: the labels, their centroids (+) and principal axes "
                 "(long line: the axis of least second moment)", fontsize=10)
    for ax in (top[0], top[1], bottom):
        ax.set_xlabel("u (column)")
        ax.set_ylabel("v (row)")
    fig.tight_layout()
    pipeline = folder / "vision_pipeline.png"
    fig.savefig(pipeline, dpi=110)
    plt.close(fig)

    # Shrink and swell: the same picture's blocks with heavy pixel noise (as a poor camera's).
    rng = np.random.default_rng(seed)
    crop = grey[v0:v1, u0:u1].astype(float)
    noisy_grey = np.clip(np.round(crop + rng.normal(0.0, 32.0, crop.shape)), 0, 255)
    noisy = threshold(noisy_grey, 160, dark_objects=True)
    truth = threshold(grey[v0:v1, u0:u1], otsu, dark_objects=True)
    panels = [("noisy picture thresholded at 160", noisy), ("shrink 1", shrink(noisy)),
              ("swell 1", swell(noisy)), ("open (shrink, swell)", open_(noisy)),
              ("close (swell, shrink)", close_(noisy)), ("close, then open", open_(close_(noisy)))]
    fig, axes = plt.subplots(2, 3, figsize=(12, 5.8))
    for ax, (title, image) in zip(axes.ravel(), panels):
        ax.imshow(image, cmap="gray_r", interpolation="nearest")
        ax.set_title(f"{title}\n{label_regions(image, 8)[1]} regions, "
                     f"{int((image != truth).sum())} pixels wrong", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("shrink and swell, 8-neighbourhood (pixels outside are background): the dashed "
                 "box above with Gaussian noise\n(sigma 32 grey levels) added; pixels wrong "
                 "against the noiseless picture thresholded", fontsize=11)
    fig.tight_layout()
    morphology = folder / "vision_shrink_swell.png"
    fig.savefig(morphology, dpi=110)
    plt.close(fig)
    for path in (pipeline, morphology):
        print(f"figure written to {path}")
    return [pipeline, morphology]


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--figures", action="store_true", help="redraw docs/vision_*.png too")
    args = parser.parse_args(argv)
    if args.figures:
        make_figures()
    return run(repeats=args.repeats, seed=args.seed, out=args.out)


if __name__ == "__main__":
    main()
