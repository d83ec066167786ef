"""`simulate` against `tetherquad simulate`: the same columns, every value
the same double, for the paper's four scenarios; a diverged run carries
the rows the CLI leaves in its partial file."""

import numpy as np
import pytest

import tetherquad as tq
from conftest import SCENARIOS, SHIPPED, assert_bitwise_equal, read_csv, with_


@pytest.mark.parametrize("name", SHIPPED)
def test_simulate_equals_the_cli_csv_bit_for_bit(cli, tmp_path, name):
    # Every row, except for the take-off's 1.9 M steps: every 16th of those
    # (its full CSV is 3 GB, and formatting and parsing it took 2/3 of the
    # test's 4 min; record_every's rows are tested against the CLI below).
    sc = tq.Scenario.load(SCENARIOS / name)
    every = 1 if sc.steps <= 200_000 else 16
    out = tmp_path / "run.csv"
    cli("simulate", SCENARIOS / name, "--out", out, "--record-every", every)
    assert_bitwise_equal(tq.simulate(sc, record_every=every), read_csv(out), name)


def test_record_every_keeps_the_cli_rows(cli, tmp_path):
    path = SCENARIOS / "fig3-taut-n5-T10.toml"
    out = tmp_path / "run.csv"
    cli("simulate", path, "--out", out, "--record-every", "7")
    cols = tq.simulate(path, record_every=7)
    assert_bitwise_equal(cols, read_csv(out), "record_every=7")
    # 10 000 steps: the initial row, every 7th step, the last.
    assert len(cols["t"]) == 1 + 10_000 // 7 + 1


def test_the_shipped_scenarios_are_the_repository_files():
    for name in SHIPPED:
        a = tq.Scenario.shipped(name.removesuffix(".toml"))
        b = tq.Scenario.load(SCENARIOS / name)
        assert a.to_toml() == b.to_toml()


def test_a_diverged_run_carries_the_rows_of_the_cli_partial_file(cli, tmp_path):
    text = (SCENARIOS / "fig2-taut-n1.toml").read_text()
    # Attitude gains far past RK4's bound at dt = 1e-3: diverges.
    for key, v in [("kR", "1.0"), ("kOmega", "1.0"), ("eps", "0.05")]:
        text = with_(text, "controller.attitude", key, v)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    p = cli("simulate", path, "--out", tmp_path / "run.csv", check=False)
    assert p.returncode == 1
    with pytest.raises(tq.Diverged) as e:
        tq.simulate(tq.Scenario.load(path))
    # The CLI's message after the file name, up to the word on the partial file.
    (error,) = [line for line in p.stderr.splitlines() if line.startswith("tetherquad: error: ")]
    cli_reason = error.removeprefix("tetherquad: error: ").split("; the rows up to then")[0]
    assert str(e.value) == cli_reason
    assert "diverged at t = " in str(e.value)
    assert 0 < e.value.t < 10
    assert_bitwise_equal(e.value.columns, read_csv(tmp_path / "run.partial.csv"), "partial")


def test_columns_are_the_cli_header(cli, tmp_path):
    sc = tq.Scenario.load(SCENARIOS / "fig5-flexible-n5.toml")
    path = tmp_path / "short.toml"
    path.write_text(sc.with_values({"simulation.duration": 0.01}).to_toml())
    cli("simulate", path, "--out", tmp_path / "o.csv")
    header = (tmp_path / "o.csv").read_text().splitlines()[0].split(",")
    assert sc.columns == header
    assert list(tq.simulate(path)) == header


def test_a_pickled_scenario_runs_the_same_bits():
    import pickle

    for name in SHIPPED:
        sc = tq.Scenario.load(SCENARIOS / name).with_values({"simulation.duration": 0.2})
        copy = pickle.loads(pickle.dumps(sc))
        assert copy.to_toml() == sc.to_toml()
        assert_bitwise_equal(tq.simulate(copy), tq.simulate(sc), name)


def test_summarize_gives_the_metrics_of_its_own_run():
    # Recomputed here from the CSV columns of `simulate` (every 10th row
    # from 5 s, as the metrics sample): the tension range, the RMS lateral
    # deviation of x_1, x_3 from the pivot–vehicle line, the final errors.
    sc = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": 6.0})
    m = tq.summarize(sc)
    cols = tq.simulate(sc, record_every=10)
    late = cols["t"] >= 5.0 - 1e-9
    assert m["status"] == "ok"
    T = cols["tension"][late]
    assert m["tension_range"] == pytest.approx(T.max() - T.min(), rel=1e-12)
    assert m["max_tension"] == pytest.approx(cols["tension"][1:].max(), rel=1e-12)
    x = np.stack([cols["x"], cols["y"], cols["z"]], axis=1)[late]
    d = x / np.linalg.norm(x, axis=1)[:, None]

    def rms(k):
        p = np.stack([cols[f"link{k}_{c}"] for c in "xyz"], axis=1)[late]
        lat = p - d * np.sum(p * d, axis=1)[:, None]
        return np.sqrt(np.mean(np.sum(lat * lat, axis=1)))

    assert m["rms_lateral_x1"] == pytest.approx(rms(1), rel=1e-12)
    assert m["rms_lateral_x3"] == pytest.approx(rms(3), rel=1e-12)
    xd = np.array([cols["xd_x"][-1], cols["xd_y"][-1], cols["xd_z"][-1]])
    assert m["final_position_error"] == pytest.approx(np.linalg.norm(x[-1] - xd), rel=1e-12)
    assert m["final_eq"] == cols["eq"][-1] and m["final_eR"] == cols["eR"][-1]
    # A one-link run has no joint off the line: NaN, as the CLI's sweep writes.
    one = tq.summarize(tq.Scenario.shipped("fig2-taut-n1").with_values({"simulation.duration": 6.0}))
    assert np.isnan(one["rms_lateral_x1"]) and np.isnan(one["rms_lateral_x3"])
