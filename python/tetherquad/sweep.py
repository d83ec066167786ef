"""``python -m tetherquad.sweep SCENARIO --set KEY=V1,V2,... --out FILE.csv [--ray ADDRESS]``

The same grid and the same rows as ``tetherquad sweep`` (one row per grid
point, in grid order: the values, then ``final_eq, final_eR,
final_tension_error, max_tension, rms_lateral_x1, rms_lateral_x3,
max_lateral, final_position_error, status, tension_range, max_moment``), byte for byte: the grid, its
validation and each row come from the Rust crate (``tetherquad::sweep``)
through the extension; this module only distributes the grid points.

Without ``--ray`` the points run locally on all cores. With ``--ray
ADDRESS`` (``auto`` for the cluster this machine belongs to, ``local`` for
a Ray started here) they run as Ray tasks, a batch of grid points per task,
so that a cluster runs what one machine cannot.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import tempfile
from typing import Optional, Sequence

from . import _native


def plan(scenario: str, sets: Sequence[str]) -> tuple[str, str, int]:
    """Validates every grid point as the CLI does (``ValueError`` with its
    message); returns the scenario text, the CSV header and the grid size."""
    return _native._sweep_plan(scenario, list(sets))


def batches(n: int, size: int) -> list[list[int]]:
    """Grid indices 0..n in consecutive batches of at most ``size``."""
    return [list(range(k, min(k + size, n))) for k in range(0, n, size)]


def _ray_batch(text: str, shown: str, sets: list[str], indices: list[int]) -> list[str]:
    # One Ray task: a batch of grid points on one core, in Rust.
    return _native._sweep_rows(text, shown, sets, indices, 1)


def rows(
    scenario: str,
    sets: Sequence[str],
    use_ray: bool = False,
    ray_address: Optional[str] = None,
    batch: Optional[int] = None,
    threads: Optional[int] = None,
) -> tuple[str, list[str]]:
    """The sweep's header and rows (CSV lines without newlines), in grid order.

    ``use_ray``: run as Ray tasks; Ray is initialised with ``ray_address``
    unless it already is (a test's ``ray.init(num_cpus=2)``). ``batch``:
    grid points per task (default: about four tasks per CPU of the cluster).
    ``threads``: local threads (default: all cores).
    """
    sets = list(sets)
    shown = os.fspath(scenario)
    text, header, n = plan(shown, sets)
    if not use_ray:
        t = threads or os.cpu_count() or 1
        return header, _native._sweep_rows(text, shown, sets, list(range(n)), t)
    import ray

    if not ray.is_initialized():
        if ray_address in (None, "local"):
            ray.init()
        else:
            ray.init(address=ray_address)
    cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
    size = batch or max(1, math.ceil(n / (4 * cpus)))
    task = ray.remote(num_cpus=1)(_ray_batch)
    text_ref = ray.put(text)
    futures = [task.remote(text_ref, shown, sets, b) for b in batches(n, size)]
    out: list[str] = []
    for part in ray.get(futures):
        out.extend(part)
    return header, out


def write_atomic(path: str, text: str) -> None:
    """Writes ``path`` under a temporary name, renamed when complete: a
    failed run never leaves a partial file under the final name."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tetherquad-", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tetherquad.sweep",
        description="tetherquad sweep, locally or as Ray tasks: the same grid and rows as the CLI.",
    )
    p.add_argument("scenario", help="scenario file (TOML) the grid varies")
    p.add_argument(
        "--set",
        dest="sets",
        action="append",
        required=True,
        metavar="KEY=V1,V2,...",
        help="KEY a dotted TOML path (repeatable), e.g. controller.taut.tension=5,10,20",
    )
    p.add_argument("--out", required=True, help="output CSV")
    p.add_argument(
        "--ray",
        metavar="ADDRESS",
        help="run as Ray tasks on the cluster at ADDRESS (auto: the one this machine is in; local: start one here)",
    )
    p.add_argument("--batch", type=int, help="grid points per Ray task (default: ~4 tasks per CPU)")
    p.add_argument("--threads", type=int, help="local threads (default: all cores)")
    a = p.parse_args(argv)
    if a.batch is not None and a.batch < 1:
        p.error(f"--batch must be ≥ 1, got {a.batch}")
    try:
        header, lines = rows(
            a.scenario, a.sets, use_ray=a.ray is not None, ray_address=a.ray, batch=a.batch, threads=a.threads
        )
        write_atomic(a.out, header + "\n" + "".join(line + "\n" for line in lines))
    except (ValueError, OSError) as e:
        print(f"tetherquad: error: {e}", file=sys.stderr)
        return 1
    # Axis values (arrays) and reasons may hold quoted commas: read as CSV.
    status = header.split(",").index("status") - len(header.split(","))
    failed = sum(1 for row in csv.reader(lines) if row[status] != "ok")
    print(f"tetherquad: {len(lines)} runs ({failed} diverged) written to {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
