"""Feature sets: by hand, equal to `topograsp features extract`, HAF generation, errors."""

import numpy as np
import pytest

import topograsp


def box_grid():
    # A 0.05 m box over the 4 centre cells of a 14 x 14 grid.
    g = np.zeros((14, 14), np.float32)
    g[6:8, 6:8] = 0.05
    return g


def test_values_by_hand():
    fs = topograsp.FeatureSet("cf,dicf")
    assert len(fs) == 13 and fs.names[0] == "cf_r0" and fs.families == [("cf", 7), ("dicf", 6)]
    x = fs.extract(box_grid())
    assert x.shape == (13,) and x.dtype == np.float64
    assert abs(x[0] - 0.05) < 1e-9  # cf_r0: mean of the 4 centre cells
    assert abs(x[1] - (0.0 - 0.05)) < 1e-9  # cf_r1: ring 1 (0) minus inside (0.05)
    assert abs(x[7] - 0.0) < 1e-9  # dicf_r1: the 4 centre cells are all equal
    assert abs(x[8] - 0.05) < 1e-9  # dicf_r2: max 0.05 - min 0
    assert len(topograsp.FeatureSet("all")) == 343
    # a 20 x 20 grid: the centred window starts at (3, 3)
    big = np.zeros((20, 20), np.float32)
    big[3:17, 3:17] = box_grid()
    np.testing.assert_array_equal(fs.extract(big), x)
    np.testing.assert_array_equal(fs.extract_at(big, 3, 3), x)
    w = fs.extract_windows(big)
    assert w.shape == (7, 7, 13)
    np.testing.assert_array_equal(w[3, 3], x)


def test_equal_to_the_cli(tmp_path, cli, synth_dir):
    ds = topograsp.GridDataset.read(synth_dir / "grids-train")
    for spec in ["all", "bcf,cf"]:
        out = tmp_path / "f.npy"
        cli("features", "extract", "--defs", spec, "--grids", synth_dir / "grids-train", "-o", out)
        np.testing.assert_array_equal(topograsp.FeatureSet(spec).extract(ds.grids), np.load(out))
    # every window of one grid (a 20 x 20 grid of a scene)
    scene = next(iter(topograsp.synth.scenes("small", 1, seed=3)))
    g = topograsp.height_grid(scene.points_in_table(), 20)
    np.save(tmp_path / "g.npy", g)
    cli("features", "extract", "--defs", "all", "--grid", tmp_path / "g.npy", "--all-windows", "-o", tmp_path / "w.npy")
    got = topograsp.FeatureSet("all").extract_windows(g)
    np.testing.assert_array_equal(got.reshape(-1, 343), np.load(tmp_path / "w.npy"))


def test_definition_files_and_toml_round_trip(tmp_path, shared):
    fischinger = topograsp.FeatureSet(shared / "haf" / "Features.txt", haf_grasping_compat=True)
    assert fischinger.haf_grasping_compat
    p = tmp_path / "bcf.toml"
    p.write_text(topograsp.FeatureSet("bcf").to_toml())
    g = box_grid()
    np.testing.assert_array_equal(topograsp.FeatureSet(str(p)).extract(g), topograsp.FeatureSet("bcf").extract(g))


def test_generate_haf_equals_the_cli(tmp_path, cli, synth_dir):
    r = cli("features", "generate", "--grids", synth_dir / "grids-train", "--count", 10, "-o", tmp_path / "h.toml")
    rows = [line.split("\t") for line in r.stdout.splitlines()[1:]]
    ds = topograsp.GridDataset.read(synth_dir / "grids-train")
    gen = topograsp.generate_haf(ds.grids, ds.labels, count=10)
    assert gen.features.names == [name for name, _, _ in rows]
    assert [f"{s:.6f}" for s in gen.fscores] == [s for _, s, _ in rows]
    assert gen.n_candidates > 60000
    g = ds.grids[:5]
    np.testing.assert_array_equal(gen.features.extract(g), topograsp.FeatureSet(str(tmp_path / "h.toml")).extract(g))


def test_errors():
    with pytest.raises(ValueError, match=r"is neither a built-in set \(haf, shaf, cf, dicf, bcf, all\) nor an existing file or folder"):
        topograsp.FeatureSet("bfc")
    g = box_grid()
    g[2, 3] = np.nan
    with pytest.raises(ValueError, match=r"grid 0: cell row 2, column 3 is NaN; features need a finite height in every cell"):
        topograsp.FeatureSet("cf").extract(g)
    with pytest.raises(ValueError, match="a 10 x 14 grid is smaller than the 14 x 14 window"):
        topograsp.FeatureSet("cf").extract(np.zeros((10, 14)))
    with pytest.raises(ValueError, match=r"window at \(1, 0\): the 14 x 14 window does not fit the 14 x 14 grid"):
        topograsp.FeatureSet("cf").extract_at(np.zeros((14, 14)), 1, 0)
    with pytest.raises(ValueError, match=r"expected \(n, rows, cols\) grids or one \(rows, cols\) grid"):
        topograsp.FeatureSet("cf").extract(np.zeros(14))
