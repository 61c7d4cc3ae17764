"""Simulated scenes in memory equal the files `topograsp synth` writes."""

import json

import numpy as np
import pytest

import topograsp
from topograsp import synth


def test_scenes_equal_the_cli_files(tmp_path, cli, synth_dir):
    manifest = json.loads((synth_dir / "s" / "train" / "manifest.json").read_text())
    got = list(synth.scenes("small", 24, seed=3))
    assert len(got) == 24 == len(manifest["scenes"])
    for scene, rec in zip(got, manifest["scenes"]):
        pts = topograsp.read_cloud(synth_dir / "s" / "train" / rec["file"])
        np.testing.assert_array_equal(scene.points, pts)
        assert (scene.index, scene.file, scene.label, scene.chunk, scene.cause) == (
            rec["index"], rec["file"], rec["label"], rec["chunk"], rec["cause"])
        assert scene.camera == topograsp.CameraPose.of(rec["camera"])
        assert (scene.width_m, scene.depth_m, scene.centre_object) == (
            rec["width_m"], rec["depth_m"], rec["centre_object"])
        assert scene.objects == rec["objects"]
    test = list(synth.scenes("small", 8, seed=3, split="test"))
    tm = json.loads((synth_dir / "s" / "test" / "manifest.json").read_text())
    np.testing.assert_array_equal(test[5].points, topograsp.read_cloud(synth_dir / "s" / "test" / tm["scenes"][5]["file"]))


def test_parameters_and_errors():
    s = synth.scenes("small", 3, seed=1, positive_fraction=1.0)
    assert len(s) == 3 and s.config["positive_fraction"] == 1.0
    assert [sc.label for sc in s] == [1, 1, 1]
    assert len(synth.scenes("small")) == 300 and len(synth.scenes("thesis", split="test")) == 560
    with pytest.raises(ValueError, match=r'unknown synth preset "tiny" \(presets: thesis, small\)'):
        synth.scenes("tiny")
    with pytest.raises(ValueError, match="unknown field `clutterr`"):
        synth.scenes("small", 2, clutterr=1)
    with pytest.raises(ValueError, match=r"positive_fraction"):
        synth.scenes("small", 2, positive_fraction=2.0)
    with pytest.raises(ValueError, match='split "val": expected train or test'):
        synth.scenes("small", 2, split="val")
