"""Height grids: equal to `topograsp grid`, by hand, flips, datasets both ways."""

import numpy as np
import pytest

import topograsp
from topograsp import synth


def test_binning_by_hand():
    # x = 0.005 m is in row 7, y = -0.065 m in column 0; the highest point wins
    g = topograsp.height_grid([[0.005, -0.065, 0.05], [0.005, -0.065, 0.02]])
    assert g.shape == (14, 14) and g.dtype == np.float32
    want = np.zeros((14, 14), np.float32)
    want[7, 0] = 0.05
    np.testing.assert_array_equal(g, want)
    np.testing.assert_array_equal(topograsp.flip(g, "mirror_j")[7, 13], np.float32(0.05))
    np.testing.assert_array_equal(topograsp.flip(g, "mirror_i")[6, 0], np.float32(0.05))
    np.testing.assert_array_equal(topograsp.flip(g[None], "both")[0, 6, 13], np.float32(0.05))
    nan = topograsp.height_grid([[0.005, -0.065, 0.05]], fill="nan")
    assert np.isnan(nan).sum() == 195 and nan[7, 0] == np.float32(0.05)
    low = topograsp.height_grid([[0.005, -0.065, 0.05], [0.0, 0.0, 0.02]], fill="min")
    assert low[0, 0] == np.float32(0.02)
    fixed = topograsp.height_grid([[0.005, -0.065, 0.05]], fill=-0.01)
    assert fixed[0, 0] == np.float32(-0.01)
    # non-finite points are left out, as the readers leave them out
    np.testing.assert_array_equal(
        topograsp.height_grid([[0.005, -0.065, 0.05], [np.nan, 0, 1], [0, 0, np.inf]]), want
    )
    np.testing.assert_array_equal(
        topograsp.flip_points([[1, 2, 3]], "both"), np.array([[-1, -2, 3]], np.float32)
    )


def test_equal_to_the_cli(tmp_path, cli, shared):
    scene = shared / "haf" / "pcd1.pcd"
    pts = topograsp.read_cloud(scene)
    cases = [
        (dict(size=56, z_offset_m=0.15, center=(0.02, -0.01, 0)),
         ["--size", 56, "--z-offset", 0.15, "--center", "0.02,-0.01,0"]),
        (dict(size=30, roll_deg=30, approach=(0.2, 0, 1), resolution_m=0.005),
         ["--size", 30, "--roll", 30, "--approach", "0.2,0,1", "--resolution", 0.005]),
        (dict(size=14, fill="nan"), ["--fill", "nan"]),
    ]
    for k, (kwargs, args) in enumerate(cases):
        out = tmp_path / f"g{k}.npy"
        cli("grid", scene, *args, "--format", "npy", "-o", out)
        want = np.load(out)
        got = topograsp.height_grid(pts, **kwargs)
        np.testing.assert_array_equal(got, want)


def test_bad_options_raise_the_library_messages():
    with pytest.raises(ValueError, match=r"^bad grid configuration: rows = 0: expected 1..=4096$"):
        topograsp.height_grid([[0, 0, 0]], size=0)
    with pytest.raises(ValueError, match=r'fill "lowest": expected zero, nan, min or a finite height in metres'):
        topograsp.height_grid([[0, 0, 0]], fill="lowest")
    with pytest.raises(ValueError, match="flip \"sideways\": expected none, mirror_j, mirror_i or both"):
        topograsp.flip(np.zeros((14, 14)), "sideways")


def test_dataset_from_python_matches_the_cli_pipeline(tmp_path, cli, synth_dir):
    # The CLI's grid dataset of a synth split = the Python scenes, moved to the table frame
    # and binned (with flips), and it reads back identically.
    ds = topograsp.GridDataset.read(synth_dir / "grids-train")
    assert len(ds) == 4 * 24 and ds.rows == 14 and ds.fill == "zero"
    assert ds.chunks is not None and set(ds.chunks.tolist()) <= {1, 2, 3, 4, 5}
    k = 0
    for scene in synth.scenes("small", 24, seed=3):
        g0 = topograsp.height_grid(scene.points_in_table())
        for f in topograsp.FLIPS:
            g = topograsp.flip(g0, f)
            np.testing.assert_array_equal(g, ds.grids[k], err_msg=f"scene {scene.index} {f}")
            assert ds.labels[k] == scene.label and ds.chunks[k] == scene.chunk
            assert ds.flips[k] == f and ds.groups[k] == ds.groups[4 * scene.index]
            k += 1
    assert k == len(ds)
    # written by Python, read by the CLI: the same feature rows
    ds.write(tmp_path / "copy")
    back = topograsp.GridDataset.read(tmp_path / "copy")
    np.testing.assert_array_equal(back.grids, ds.grids)
    assert back.sources == ds.sources and back.flips == ds.flips
    np.testing.assert_array_equal(back.groups, ds.groups)
    np.testing.assert_array_equal(back.chunks, ds.chunks)
    for d in ("grids-train", "copy"):
        src = synth_dir / d if d != "copy" else tmp_path / d
        cli("features", "extract", "--defs", "cf", "--grids", src, "-o", tmp_path / f"{d}.npy")
    np.testing.assert_array_equal(np.load(tmp_path / "copy.npy"), np.load(tmp_path / "grids-train.npy"))


def test_dataset_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="meta.json"):
        topograsp.GridDataset.read(tmp_path / "none")
    with pytest.raises(ValueError, match=r"labels: label of row 1 is 0 \(expected \+1 or -1"):
        topograsp.GridDataset(np.zeros((2, 14, 14)), [1, 0])
    with pytest.raises(ValueError, match="flips: 1 entries for 2 grids"):
        topograsp.GridDataset(np.zeros((2, 14, 14)), [1, -1], flips=["none"])
