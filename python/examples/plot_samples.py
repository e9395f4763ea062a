"""Samples 20 trajectories from a demo run's CMP for one held-out image and plots them over it.

    PYTHONPATH=$PWD/python /usr/bin/python3 python/examples/plot_samples.py runs/demo/<time> \
        [--node train_cmp] [--index 0] [--samples 20] [--out docs/img/python-samples.png]

Exports the run's model with `cmpflow export model RUN_DIR/NODE` (a node restored from the cache
is found in its cache entry; --cache names the run's cache), loads it with cmpflow.models.load,
samples position-space weights for test image --index and its task, rebuilds each path with
cmpflow.primitives.reconstruct and draws it through the dataset's camera with matplotlib
(python3-matplotlib). docs/python.md.
"""

import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

import cmpflow
from cmpflow import models, primitives, runs


def project(camera, points):
    """Base-frame points (N x 3) -> pixels (N x 2): the pinhole of common::Camera::project."""
    p = (np.asarray(points) - camera.position) @ camera.rotation  # R^T (p - c), row by row
    return np.stack([camera.fx * p[:, 0] / p[:, 2] + camera.cx,
                     camera.fy * p[:, 1] / p[:, 2] + camera.cy], 1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", help="a run of graphs/demo.yaml (or any run with a CMP and a dataset)")
    ap.add_argument("--node", default="train_cmp", help="the training node (default train_cmp)")
    ap.add_argument("--dataset", default=None, help="the dataset node (default: the run's one "
                                                   "scene.BuildDataset node)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--index", type=int, default=0, help="the held-out demonstration")
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0, help="torch's seed for the latent noise")
    ap.add_argument("--cache", default=None, help="the run's --cache")
    ap.add_argument("--out", default="python-samples.png")
    a = ap.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import torch

    run = runs.open(a.run_dir, cache=a.cache)
    node = a.dataset or next(n for n, v in run.nodes.items() if v["type"] == "scene.BuildDataset")
    ds = run.dataset(node)
    split = ds[a.split]
    image, task = split.images[a.index], int(split.tasks[a.index])

    with tempfile.TemporaryDirectory() as tmp:
        cmd = [runs.find_binary(), "export", "model", os.path.join(run.path, a.node),
               "--out", os.path.join(tmp, "model")]
        if a.cache:
            cmd += ["--cache", a.cache]
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        model = models.load(os.path.join(tmp, "model"))
    torch.manual_seed(a.seed)
    w = model.sample(image, task, n=a.samples)  # samples x W, position-space weights
    basis, space = model.basis()
    if space != "position":
        raise cmpflow.Error("%s learned %s-space weights; plot a position-space CMP" % (a.node, space))
    paths = primitives.reconstruct(w, kernels=basis.kernels, width=basis.width, dims=basis.dims)

    fig, ax = plt.subplots(figsize=(4, 4), dpi=150)
    ax.imshow(image)
    for p in paths.positions:
        uv = project(ds.camera, p)
        ax.plot(uv[:, 0], uv[:, 1], color="tab:orange", linewidth=0.8, alpha=0.7)
    demo = project(ds.camera, split.trajectories[a.index])
    ax.plot(demo[:, 0], demo[:, 1], color="white", linewidth=1.2, linestyle="--",
            label="demonstration")
    ax.plot([], [], color="tab:orange", label="%d CMP samples" % a.samples)
    ax.set_title("%s, %s image %d, target '%s'" % (a.node, a.split, a.index, ds.class_labels[task]),
                 fontsize=8)
    ax.legend(loc="lower right", fontsize=6)
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(a.out)
    print("wrote %s" % a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
