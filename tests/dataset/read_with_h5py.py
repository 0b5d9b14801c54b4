"""Reads an idvo training store with h5py alone (no idvo code) and checks what the schema
promises: frames as uint8 [N, H, W, 3] RGB, per-frame metadata of matching length, a snippet
index inside the shots, and the optional ground-truth depth as float32 [N, H, W] metres with its
source. Prints "ok <shots> <frames> depth <shots with depth>"; exits non-zero with a message
otherwise."""
import json
import sys

import h5py
import numpy as np

path = sys.argv[1]
with h5py.File(path, "r") as f:
    assert f.attrs["format"] == "idvo.snippet_store", f.attrs["format"]
    assert int(f.attrs["format_version"]) == 1
    height, width, window = int(f.attrs["height"]), int(f.attrs["width"]), int(f.attrs["window"])
    json.loads(f.attrs["options"])
    frames = 0
    lengths = []
    with_depth = 0
    for name in sorted(f["shots"]):
        shot = f["shots"][name]
        images = shot["frames"]
        assert images.dtype == np.uint8 and images.shape[1:] == (height, width, 3), images.shape
        n = images.shape[0]
        for key in ("timestamps_s", "frame_ids", "flow_px"):
            assert shot[key].shape == (n,), (name, key, shot[key].shape)
        assert shot["intrinsics"].shape == (3, 3)
        assert np.all(np.diff(shot["frame_ids"][:]) == 1), name  # consecutive frames only
        assert images[n // 2].mean() > 5  # real pixels, not an empty buffer
        if "depth" in shot:
            depth = shot["depth"]
            assert depth.dtype == np.float32 and depth.shape == (n, height, width), depth.shape
            source = depth.attrs["source"]
            assert (source.decode() if isinstance(source, bytes) else source) in ("synth_dense", "velodyne")
            values = depth[n // 2]
            assert np.all(np.isfinite(values)) and values.min() >= 0 and values.max() > 0
            with_depth += 1
        lengths.append(n)
        frames += n
    index = f["snippets"][:]
    assert index.shape[1] == 2 and int(f["snippets"].attrs["window"]) == window
    for shot, start in index:
        assert start + window <= lengths[shot]
    assert frames == int(f.attrs["frame_count"])
print("ok", len(lengths), frames, "depth", with_depth)
