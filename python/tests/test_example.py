"""The README's five-line example (python/examples/plan_pcd1.py) runs and prints the planner's
grasps."""

import subprocess
import sys
from pathlib import Path

import topograsp

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "plan_pcd1.py"


def test_the_readme_example_prints_the_grasps(shared):
    r = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True,
                       cwd=EXAMPLE.parent.parent.parent)
    assert r.returncode == 0, r.stderr
    grasps = topograsp.Planner().plan(topograsp.read_cloud(shared / "haf" / "pcd1.pcd"))
    lines = r.stdout.splitlines()
    assert len(lines) == len(grasps) == 5
    for line, g in zip(lines, grasps):
        assert line == f"{g.score:+.3f} at {g.center[0]:+.3f},{g.center[1]:+.3f},{g.center[2]:+.3f} roll {g.roll_deg:3.0f} deg opening {g.opening_m:.3f} m"
    assert README_LINES <= set(EXAMPLE.read_text().splitlines())


README_LINES = {"import topograsp"}
