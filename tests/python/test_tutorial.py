"""The tutorial in examples/python runs and writes its plot and table."""
import os
import subprocess
import sys

from conftest import SOURCE


def test_tutorial_runs(tmp_path):
    script = SOURCE / "examples" / "python" / "roughness_sweep.py"
    env = dict(os.environ, STRATA_TUTORIAL_QUICK="1")
    r = subprocess.run([sys.executable, str(script), "-o", str(tmp_path)], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "roughness_sweep.png").stat().st_size > 10000
    lines = (tmp_path / "roughness_sweep.csv").read_text().splitlines()
    assert lines[0].startswith("roughness,") and len(lines) > 3
