"""`python -m tetherquad.sweep`, locally and as Ray tasks, writes the very
bytes of `tetherquad sweep` for the same grid."""

import subprocess
import sys

import pytest

from conftest import SCENARIOS, with_

SETS = ["controller.taut.tension=10,20", "controller.taut.kq=8.0,16.0"]


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    text = with_((SCENARIOS / "fig3-taut-n5-T10.toml").read_text(), "simulation", "duration", "5.5")
    path = d / "fig3-short.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def cli_rows(cli, scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "sweep.csv"
    args = ["sweep", scenario]
    for s in SETS + ["controller.attitude.kR=0.5,1.0"]:
        args += ["--set", s]
    cli(*args, "--out", out)
    return out.read_bytes()


def python_sweep(scenario, out, *extra):
    args = [sys.executable, "-m", "tetherquad.sweep", str(scenario)]
    for s in SETS + ["controller.attitude.kR=0.5,1.0"]:
        args += ["--set", s]
    p = subprocess.run(args + ["--out", str(out), *extra], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def test_the_local_sweep_writes_the_cli_bytes(scenario, cli_rows, tmp_path):
    out = tmp_path / "py.csv"
    p = python_sweep(scenario, out)
    assert out.read_bytes() == cli_rows
    assert "8 runs" in p.stderr
    # kR = 1 with eps = 0.2 at dt = 1e-3 keeps the run alive; every row ok.
    lines = cli_rows.decode().splitlines()
    assert len(lines) == 9 and lines[0].startswith("controller.taut.tension,controller.taut.kq,controller.attitude.kR,final_eq")


def test_ray_tasks_give_the_cli_rows(scenario, cli_rows, tmp_path):
    ray = pytest.importorskip("ray")
    from tetherquad import sweep

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        header, rows = sweep.rows(
            str(scenario), SETS + ["controller.attitude.kR=0.5,1.0"], use_ray=True, batch=3
        )
    finally:
        ray.shutdown()
    assert (header + "\n" + "".join(r + "\n" for r in rows)).encode() == cli_rows


def test_a_bad_grid_point_fails_before_anything_runs_with_the_cli_message(cli, scenario, tmp_path):
    p = cli("sweep", scenario, "--set", "controller.taut.tension=10,-1", "--out", tmp_path / "c.csv", check=False)
    args = [sys.executable, "-m", "tetherquad.sweep", str(scenario), "--set", "controller.taut.tension=10,-1"]
    q = subprocess.run(args + ["--out", str(tmp_path / "p.csv")], capture_output=True, text=True)
    assert p.returncode != 0 and q.returncode != 0
    assert q.stderr.strip() == p.stderr.strip()
    assert not (tmp_path / "p.csv").exists()


def test_array_values_and_their_quotes_are_the_cli_bytes(cli, scenario, tmp_path):
    sets = ["controller.attitude.b1d=[0.0, 1.0, 0.0],[1.0, 1.0, 0.0]", "simulation.duration=0.5"]
    args = ["sweep", scenario]
    for s in sets:
        args += ["--set", s]
    cli(*args, "--out", tmp_path / "c.csv")
    from tetherquad import sweep

    header, rows = sweep.rows(str(scenario), sets, threads=2)
    text = header + "\n" + "".join(r + "\n" for r in rows)
    assert text.encode() == (tmp_path / "c.csv").read_bytes()
    assert rows[0].startswith('"[0.0, 1.0, 0.0]",0.5,')


def test_a_ray_cluster_started_with_ray_start_gives_the_cli_rows(scenario, cli_rows, tmp_path):
    """The README's cluster recipe, as a user runs it: a token (Ray 2.61
    refuses `ray start --head` without one), a head node started with
    `ray start`, then `python -m tetherquad.sweep --ray auto` in another
    process; its file is the CLI's, byte for byte."""
    pytest.importorskip("ray")
    import os
    import shutil

    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable)) or shutil.which("ray")
    assert ray_cli, "the ray command comes with ray[tune]"
    # A fresh HOME: the token of this test, not the user's ~/.ray.
    env = dict(os.environ, HOME=str(tmp_path), RAY_USAGE_STATS_ENABLED="0")
    env.pop("RAY_ADDRESS", None)

    def ray(*args, check=True):
        p = subprocess.run([ray_cli, *args], capture_output=True, text=True, env=env, timeout=180)
        assert not check or p.returncode == 0, f"ray {' '.join(args)}: {p.stdout}\n{p.stderr}"
        return p

    ray("get-auth-token", "--generate")
    assert (tmp_path / ".ray" / "auth_token").exists()
    ray("start", "--head", "--port=6391", "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats")
    try:
        out = tmp_path / "cluster.csv"
        args = [sys.executable, "-m", "tetherquad.sweep", str(scenario)]
        for s in SETS + ["controller.attitude.kR=0.5,1.0"]:
            args += ["--set", s]
        p = subprocess.run(
            args + ["--out", str(out), "--ray", "auto", "--batch", "3"],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )
        assert p.returncode == 0, p.stderr
        assert "Connected to Ray cluster" in p.stderr or "Connecting to existing Ray cluster" in p.stderr, p.stderr
        assert out.read_bytes() == cli_rows
    finally:
        ray("stop", "--force", check=False)


def test_an_open_loop_grid_in_lanes_gives_each_point_s_own_summary(cli, tmp_path):
    # Eight free chains of n = 4 (the points go four at a time in SIMD
    # lanes); each row's numbers are those of that point run alone.
    import tetherquad as tq

    base = tmp_path / "chain.toml"
    d = "[0.3, 0.0, 1.0]"
    base.write_text(
        f"""[quadrotor]
mass = 0.755
inertia = [0.0043, 0.0043, 0.0080]
[tether]
links = 4
mass = 0.3
length = 5.0
[initial]
directions = [{", ".join([d] * 4)}]
[controller]
mode = "none"
[simulation]
dt = 0.002
duration = 5.5
"""
    )
    out = tmp_path / "sweep.csv"
    sets = ["tether.mass=0.2,0.3,0.4,0.5", "quadrotor.mass=0.7,0.9"]
    # On one thread the eight points go in two groups of four lanes
    # whatever the machine's cores (the CLI's grouping depends on them).
    from tetherquad import _native

    text, head, n = _native._sweep_plan(str(base), sets)
    rows = _native._sweep_rows(text, str(base), sets, list(range(n)), 1)
    args = ["sweep", base]
    for s in sets:
        args += ["--set", s]
    cli(*args, "--out", out)
    lines = out.read_text().splitlines()
    assert lines == [head] + rows, "the CLI's rows, grouped for its cores, are the same"
    header = lines[0].split(",")
    assert len(lines) == 9
    sc = tq.Scenario.load(str(base))
    for line in lines[1:]:
        cells = dict(zip(header, line.split(",")))
        point = sc.with_values({"tether.mass": float(cells["tether.mass"]), "quadrotor.mass": float(cells["quadrotor.mass"])})
        alone = tq.summarize(point)
        assert cells["status"] == "ok" == alone["status"]
        for key in ("max_tension", "rms_lateral_x1", "rms_lateral_x3", "max_lateral", "tension_range", "max_moment"):
            assert float(cells[key]).hex() == float(alone[key]).hex() or (cells[key] == "NaN" and alone[key] != alone[key]), (key, cells[key], alone[key])
        assert float(cells["max_tension"]) > 0 and float(cells["rms_lateral_x1"]) > 0
