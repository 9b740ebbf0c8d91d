"""The example notebook's script runs and writes its images; the notebook holds the
script's cells."""

from __future__ import annotations

import subprocess
import sys


def test_lecture_script_runs(root, tmp_path):
    script = root / "examples" / "python" / "lecture.py"
    r = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("terms.png", "shading.png", "turntable.png"):
        assert (tmp_path / name).stat().st_size > 1000, name


def test_notebook_is_the_script(root):
    maker = root / "examples" / "python" / "make_notebook.py"
    r = subprocess.run([sys.executable, str(maker), "--check"])
    assert r.returncode == 0, "examples/python/lecture.ipynb is stale: run make_notebook.py"
