"""The boundary itself: panics become exceptions, arrays are converted or refused."""

import numpy as np
import pytest

import topograsp
from topograsp import _native


def test_a_panic_is_a_runtime_error_not_an_abort():
    with pytest.raises(RuntimeError, match="internal error in topograsp .*debug_panic was called"):
        _native.debug_panic()
    # the interpreter is still fine
    assert topograsp.height_grid([[0, 0, 0.1]]).max() == np.float32(0.1)


def test_arrays_are_converted_or_refused():
    g = topograsp.height_grid(np.array([[0, 0, 1]], dtype=np.int64))  # ints converted
    assert g.max() == 1.0
    pts = np.zeros((3, 6), np.float32)[:, ::2]  # not contiguous: converted
    assert topograsp.height_grid(pts).shape == (14, 14)
    X = np.asfortranarray(np.arange(12, dtype=np.float32).reshape(6, 2))
    m = topograsp.Model.train(X, [1, -1] * 3, "knn", k=1)
    np.testing.assert_array_equal(m.predict(X), [1, -1] * 3)
    with pytest.raises(ValueError, match="expected numbers, got an array of dtype complex128"):
        m.predict(np.zeros((2, 2), complex))
    with pytest.raises(ValueError, match="X: expected numbers, got an object array"):
        m.predict(np.array([[1, "a"]], dtype=object))
    with pytest.raises(ValueError, match=r"points: shape \(4,\), expected \(N, 3\)"):
        topograsp.height_grid(np.zeros(4))
    with pytest.raises(ValueError, match=r"groups: values from -1 to 0 do not fit uint64"):
        topograsp.Model.train(X, [1, -1] * 3, "knn", groups=[-1, 0, 0, 0, 0, 0])
    # the native layer refuses what the Python layer would have converted
    with pytest.raises(TypeError):
        _native.height_grid(np.zeros((2, 3)), 14, 14, 0.01, "zero", (0, 0, 0), (0, 0, 1), 0.0, 0.0)
    with pytest.raises(ValueError, match="not C-contiguous"):
        _native.flip_points(np.zeros((3, 6), np.float32)[:, ::2], "none")


def test_the_stubs_name_exactly_what_the_extension_has():
    import ast
    from pathlib import Path

    stub = ast.parse((Path(topograsp.__file__).parent / "_native.pyi").read_text())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.FunctionDef):
            declared[node.name] = None
        elif isinstance(node, ast.ClassDef):
            declared[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")
            }
    public = {n for n in dir(_native) if not n.startswith("_")}
    assert set(declared) == public
    for name, members in declared.items():
        if members is not None:
            have = {n for n in dir(getattr(_native, name)) if not n.startswith("__")}
            assert members == have, name
    assert (Path(topograsp.__file__).parent / "py.typed").is_file()
