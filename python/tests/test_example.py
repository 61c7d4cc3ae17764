"""The README's five-line example (python/examples/plan_pcd1.py): the README shows exactly that
file, and run from the repository root it prints the planner's grasps on pcd1."""

import re
import subprocess
import sys
from pathlib import Path

import topograsp

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "plan_pcd1.py"
ROOT = EXAMPLE.parent.parent.parent


def test_the_readme_shows_the_example():
    text = EXAMPLE.read_text()
    assert len(text.strip().splitlines()) == 5
    readme = (ROOT / "README.md").read_text()
    assert f"```python\n{text}```" in readme
    assert f"```python\n{text}```" in (ROOT / "python" / "README.md").read_text()


def test_the_example_prints_the_grasps(shared):
    r = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    grasps = topograsp.Planner().plan(topograsp.read_cloud(shared / "haf" / "pcd1.pcd"))
    assert r.stdout.splitlines() == [str(g) for g in grasps] and len(grasps) == 5
    g = grasps[0]
    x, y, z = g.center
    assert str(g) == (f"score {g.score:+.3f} at ({x:+.3f}, {y:+.3f}, {z:+.3f}) m, "
                      f"roll {g.roll_deg:.0f} deg, opening {g.opening_m:.3f} m")
    assert re.fullmatch(r"score [+-]\d\.\d{3} at \(([+-]\d\.\d{3}(, )?){3}\) m, roll \d+ deg, "
                        r"opening 0\.\d{3} m", str(g))
