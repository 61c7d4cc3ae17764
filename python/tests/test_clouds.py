"""Clouds and frames: files round trip, fields, warnings, errors, transforms by hand."""

import math
import warnings

import numpy as np
import pytest

import topograsp


def test_pcd_and_ply_round_trip_every_encoding(tmp_path):
    pts = np.array([[0.1, -0.2, 0.3], [1.0, 2.0, 3.0], [-0.5, 0.25, 1e-3]], dtype=np.float32)
    for name, encodings in [
        ("c.pcd", ["ascii", "binary", "binary_compressed", None]),
        ("c.ply", ["ascii", "binary_little_endian", "binary_big_endian", None]),
    ]:
        for enc in encodings:
            p = tmp_path / name
            topograsp.write_cloud(p, pts, enc)
            back = topograsp.read_cloud(p)
            assert back.dtype == np.float32 and back.shape == (3, 3)
            np.testing.assert_array_equal(back, pts)


def test_float64_and_fortran_points_are_converted(tmp_path):
    pts = np.asfortranarray(np.array([[0.5, 0.25, 1.0], [2.0, 3.0, 4.0]]))
    topograsp.write_cloud(tmp_path / "a.pcd", pts)
    np.testing.assert_array_equal(topograsp.read_cloud(tmp_path / "a.pcd"), pts.astype(np.float32))


def test_fields_of_kept_points_and_warnings(tmp_path):
    text = (
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
        "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
        "0 0 1 5\nnan 0 1 6\n0.5 0.25 1 7\n"
    )
    p = tmp_path / "f.pcd"
    p.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pts, fields = topograsp.read_cloud(p, fields=True)
    np.testing.assert_array_equal(pts, [[0, 0, 1], [0.5, 0.25, 1]])
    assert list(fields) == ["intensity"]
    np.testing.assert_array_equal(fields["intensity"], [[5.0], [7.0]])
    msgs = [str(w.message) for w in caught if issubclass(w.category, topograsp.CloudWarning)]
    assert msgs == [f"{p}: 1 points with NaN or infinite coordinates were dropped"]


def test_shared_haf_scene_reads(shared):
    pts = topograsp.read_cloud(shared / "haf" / "pcd1.pcd")
    assert pts.shape == (2935, 3) and pts.dtype == np.float32
    assert np.isfinite(pts).all()


def test_errors_are_the_cli_messages(tmp_path, cli):
    missing = tmp_path / "nope.pcd"
    with pytest.raises(FileNotFoundError) as e:
        topograsp.read_cloud(missing)
    r = cli("grasp", missing, ok=False)
    assert r.returncode == 2
    assert str(e.value).splitlines()[0] in r.stderr
    assert str(e.value).startswith(f"{missing}: cannot read: No such file or directory")
    with pytest.raises(ValueError, match=r"unknown point cloud extension \"xyz\": expected .pcd or .ply"):
        topograsp.read_cloud(tmp_path / "a.xyz")
    bad = tmp_path / "bad.pcd"
    bad.write_text("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n")
    with pytest.raises(ValueError) as e:
        topograsp.read_cloud(bad)
    r = cli("grasp", bad, ok=False)
    assert str(e.value).splitlines()[0] in r.stderr and "line 9" in str(e.value)
    with pytest.raises(ValueError, match=r"shape \(2, 2\), expected \(N, 3\)"):
        topograsp.write_cloud(tmp_path / "x.pcd", np.zeros((2, 2)))
    with pytest.raises(ValueError, match="expected numbers, got an array of dtype <U1"):
        topograsp.write_cloud(tmp_path / "x.pcd", np.array([["a", "b", "c"]]))
    with pytest.raises(ValueError, match="a PCD file is ascii, binary or binary_compressed"):
        topograsp.write_cloud(tmp_path / "x.pcd", np.zeros((1, 3)), "gzip")


def test_table_from_camera_by_hand():
    # A camera 1 m above the table looking down (roll 180 degrees): (0, 0, 0.8) in the camera
    # frame is 0.2 m above the table.
    pose = topograsp.CameraPose.from_degrees(0, 0, 1, 180, 0, 0)
    out = topograsp.table_from_camera(np.array([[0.0, 0.0, 0.8], [0.1, 0.0, 1.0]]), pose)
    np.testing.assert_allclose(out, [[0, 0, 0.2], [0.1, 0, 0]], atol=1e-7)
    m = pose.matrix()
    assert m.shape == (4, 4) and m[3].tolist() == [0, 0, 0, 1]
    np.testing.assert_allclose(m[:3, :3] @ np.array([0.1, 0, 1.0]) + m[:3, 3], [0.1, 0, 0], atol=1e-12)
    # a mapping works as well (a synth manifest's camera)
    d = {"translation_m": [0, 0, 1], "roll_rad": math.pi, "pitch_rad": 0, "yaw_rad": 0}
    np.testing.assert_array_equal(topograsp.table_from_camera([[0, 0, 0.8]], d), out[:1])
    with pytest.raises(ValueError, match="no key 'yaw_rad'"):
        topograsp.table_from_camera([[0, 0, 0.8]], {"translation_m": [0, 0, 1], "roll_rad": 0, "pitch_rad": 0})


def test_grasp_frame_by_hand():
    # minus the centre, then a roll of 90 degrees: x -> y
    out = topograsp.to_grasp_frame([[0.11, 0.0, 0.0]], center=(0.1, 0, 0), roll_deg=90)
    np.testing.assert_allclose(out, [[0.0, 0.01, 0.0]], atol=1e-8)
    # the lift is added after the approach rotation
    out = topograsp.to_grasp_frame([[0.0, 0.0, 0.05]], z_offset_m=0.15)
    np.testing.assert_allclose(out, [[0, 0, 0.2]], atol=1e-7)
    # approach from below flips z (a = pi about x)
    np.testing.assert_allclose(topograsp.grasp_frame_matrix(approach=(0, 0, -1))[2, 2], -1.0)
    with pytest.raises(ValueError, match=r"approach \(0, 0, 0\) has no direction"):
        topograsp.to_grasp_frame([[0, 0, 0]], approach=(0, 0, 0))
