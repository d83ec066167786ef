"""The Ray Tune example runs: three trials on a local Ray, the first Fig. 3's own gains."""

import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "tune_gains.py"


def test_the_tune_example_finds_gains():
    pytest.importorskip("ray.tune")
    p = subprocess.run(
        [sys.executable, str(EXAMPLE), "--samples", "3", "--duration", "5.5", "--cpus", "2", "--seed", "3"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    best = [l for l in p.stdout.splitlines() if l.startswith("best of 3: ")]
    assert len(best) == 1, p.stdout[-3000:]
    assert "RMS lateral" in best[0] and "inf" not in best[0]
    # Fig. 3's own gains are the first trial, so the best is at most theirs
    # (the same Rust run: equal when no draw beats them).
    own = [l for l in p.stdout.splitlines() if l.startswith("Fig. 3's own gains")]
    assert len(own) == 1, p.stdout[-3000:]
    number = lambda line: float(re.search(r"RMS lateral ([0-9.]+) m", line).group(1))
    assert number(best[0]) <= number(own[0])
