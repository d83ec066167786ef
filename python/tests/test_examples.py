"""The Ray Tune example runs (a smoke test: two trials on a local Ray)."""

import pathlib
import subprocess
import sys

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "tune_gains.py"


def test_the_tune_example_finds_gains():
    pytest.importorskip("ray.tune")
    p = subprocess.run(
        [sys.executable, str(EXAMPLE), "--samples", "2", "--duration", "5.5", "--cpus", "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    best = [l for l in p.stdout.splitlines() if l.startswith("best of 2: ")]
    assert len(best) == 1, p.stdout[-3000:]
    assert "RMS lateral" in best[0] and "inf" not in best[0]
