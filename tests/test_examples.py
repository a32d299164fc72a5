"""The examples in examples/ run as documented."""

import subprocess
import sys

from support import REPO


def test_plain_ompl_example_runs(tmp_path):
    out = subprocess.run([sys.executable, str(REPO / "examples" / "plain_ompl.py")],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("from (1.0, 1.0): Exact solution")
    assert "grid_s 0.0 ms, wave_s 0.0 ms" in lines[1]  # second query reused the field
    assert lines[-1].startswith("ot.Benchmark ran PotentialAStar and RRTConnect")
    assert list(tmp_path.glob("*.console")) == []  # OMPL's console log went to a temp folder
