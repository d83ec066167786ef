"""Shared helpers: the CLI binary to compare against, its CSV read with
Python's float() (the CSV's shortest round-trip text gives the exact
double back), and the text edits of the CLI's bad-file table."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "assets" / "scenarios"
SHIPPED = sorted(p.name for p in SCENARIOS.glob("*.toml"))


def cli_path() -> pathlib.Path:
    """The `tetherquad` binary: $TETHERQUAD_BIN, else the repository's
    release or debug build (`cargo test` builds the debug one)."""
    env = os.environ.get("TETHERQUAD_BIN")
    candidates = [pathlib.Path(env)] if env else [REPO / "target" / "release" / "tetherquad", REPO / "target" / "debug" / "tetherquad"]
    for c in candidates:
        if c.is_file():
            return c
    pytest.fail(
        "no tetherquad binary to compare with: run `cargo build --release` (or set TETHERQUAD_BIN)",
        pytrace=False,
    )


@pytest.fixture(scope="session")
def cli():
    binary = cli_path()

    def run(*args, check=True):
        p = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"tetherquad {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


def read_csv(path):
    """The CSV of `tetherquad simulate` as {column: float64 array}, parsed
    with Python's correctly rounded float() line by line into one array:
    a list of rows of Python floats would take about 40 bytes a value (13 GB
    for the 1.9 M rows of the take-off scenario) where the array takes 8."""
    with open(path) as f:
        names = f.readline().rstrip("\n").split(",")
        rows = sum(1 for _ in f)
        data = np.empty((rows, len(names)), dtype=np.float64)
        f.seek(0)
        f.readline()
        for i, line in enumerate(f):
            values = line.split(",")
            assert len(values) == len(names), f"{path}: row {i} has {len(values)} values for {len(names)} columns"
            data[i] = [float(v) for v in values]
    return {n: data[:, k] for k, n in enumerate(names)}


def assert_bitwise_equal(a, b, what=""):
    """Same columns in the same order, every value the same double (NaN included)."""
    assert list(a) == list(b), f"{what}: columns differ"
    for k in a:
        x, y = np.asarray(a[k], dtype=np.float64), np.asarray(b[k], dtype=np.float64)
        assert x.shape == y.shape, f"{what}: {k}: {x.shape} vs {y.shape}"
        same = x.view(np.uint64) == y.view(np.uint64)
        if not same.all():
            i = int(np.argmin(same))
            raise AssertionError(f"{what}: column {k} row {i}: {x[i]!r} vs {y[i]!r}")


def assert_close(a, b, what="", rel=1e-12):
    """Same columns, every value within `rel` of the column's largest
    magnitude (or of 1, for a column near 0 such as a conserved energy)."""
    assert list(a) == list(b), f"{what}: columns differ"
    for k in a:
        x, y = np.asarray(a[k], dtype=np.float64), np.asarray(b[k], dtype=np.float64)
        assert x.shape == y.shape, f"{what}: {k}: {x.shape} vs {y.shape}"
        scale = max(np.max(np.abs(y)), 1.0)
        gap = np.max(np.abs(x - y)) / scale
        assert gap <= rel, f"{what}: column {k} differs by {gap:.2e} of its scale"


def with_(text, table, key, value):
    """Replaces the first line `key = ...` inside [table] (removes it if value is None)."""
    out, in_table, done = [], False, False
    for line in text.splitlines():
        if line.startswith("["):
            in_table = line.strip() == f"[{table}]"
        if in_table and not done and line.split("=")[0].strip() == key:
            done = True
            if value is not None:
                out.append(f"{key} = {value}")
            continue
        out.append(line)
    assert done or value is None, f"{table}.{key} not in the base scenario"
    return "\n".join(out) + "\n"


def add(text, table, line):
    return text.replace(f"[{table}]\n", f"[{table}]\n{line}\n")


def pytest_sessionfinish(session, exitstatus):
    """Under CI (`.ci/run` sets CI) a skipped test fails the run: a skip
    there hides a test that should have run (a missing package, a core)."""
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = reporter.stats.get("skipped", []) if reporter else []
    if os.environ.get("CI") and skipped and session.exitstatus == 0:
        reporter.write_line(f"CI: {len(skipped)} test(s) skipped; under CI every test must run", red=True)
        session.exitstatus = 1
