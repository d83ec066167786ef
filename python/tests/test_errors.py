"""Bad input: every bad scenario file of the CLI's table (tests/cli.rs)
raises ValueError with the CLI's own one-line message; wrong types and
shapes raise TypeError or ValueError, never crash the interpreter."""

import numpy as np
import pytest

import tetherquad as tq
from conftest import SCENARIOS, add, with_

BASE = (SCENARIOS / "fig2-taut-n1.toml").read_text()
FLEX = (SCENARIOS / "fig5-flexible-n5.toml").read_text()


def flex(key, v):
    return with_(FLEX, "controller.flexible", key, v)


def open_loop(line):
    return with_(BASE, "controller", "mode", '"open-loop"') + "[controller.open_loop]\n" + line + "\n"


b = BASE
CASES = {
    "missing section": b.replace("[simulation]\ndt = 0.001\nduration = 10.0\n", ""),
    "unknown key": add(b, "tether", "colour = 3"),
    "unknown table": b + "[wind]\nspeed = 3.0\n",
    "wrong type": with_(b, "quadrotor", "mass", '"heavy"'),
    "nan": with_(b, "quadrotor", "mass", "nan"),
    "inf": with_(b, "simulation", "dt", "inf"),
    "mass <= 0": with_(b, "quadrotor", "mass", "-1.0"),
    "zero inertia": with_(b, "quadrotor", "inertia", "[0.0, 0.0043, 0.0103]"),
    "tether mass 0": with_(b, "tether", "mass", "0.0"),
    "tether length < 0": with_(b, "tether", "length", "-5.0"),
    "n = 0": with_(b, "tether", "links", "0"),
    "n absurd": with_(b, "tether", "links", "100000000"),
    "n negative": with_(b, "tether", "links", "-3"),
    "directions wrong length": with_(b, "initial", "directions", "[[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]"),
    "zero direction": with_(b, "initial", "directions", "[[0.0, 0.0, 0.0]]"),
    "omega wrong length": with_(b, "initial", "angular_velocities", "[]"),
    "non-unit quaternion": add(b, "initial", "attitude = [1.0, 1.0, 0.0, 0.0]"),
    "hanging out of reach": with_(b, "initial", "directions", None).replace(
        "[initial]\n", "[initial]\nhanging = [6.0, 0.0, 0.0]\n"
    ),
    "hanging and directions": add(b, "initial", "hanging = [1.0, 0.0, 0.0]"),
    "kq <= 0": with_(b, "controller.taut", "kq", "0.0"),
    "kw < 0": with_(b, "controller.taut", "kw", "-1.0"),
    "tension <= 0": with_(b, "controller.taut", "tension", "0.0"),
    "kR <= 0": with_(b, "controller.attitude", "kR", "-0.5"),
    "eps <= 0": with_(b, "controller.attitude", "eps", "0.0"),
    "b1d zero": with_(b, "controller.attitude", "b1d", "[0.0, 0.0, 0.0]"),
    "bad mode": with_(b, "controller", "mode", '"hover"'),
    "bad model": with_(b, "controller", "model", '"exact"'),
    "bad trajectory": with_(b, "controller.taut", "trajectory", '"circle"'),
    "flexible with n=1": with_(b, "controller", "mode", '"flexible"'),
    "dt <= 0": with_(b, "simulation", "dt", "0.0"),
    "duration <= 0": with_(b, "simulation", "duration", "-10.0"),
    "max_thrust <= 0": add(b, "quadrotor", "max_thrust = 0.0"),
    "not toml": "this is [not toml",
    "max_moment <= 0": add(b, "quadrotor", "max_moment = 0.0"),
    "max_moment < 0": add(b, "quadrotor", "max_moment = -1.0"),
    "max_moment nan": add(b, "quadrotor", "max_moment = nan"),
    "kx = 0": flex("kx", "0.0"),
    "kx < 0": flex("kx", "-4.0"),
    "kv < 0": flex("kv", "-1.0"),
    "delta = 0": flex("delta", "0.0"),
    "delta = 1": flex("delta", "1.0"),
    "delta > 1": flex("delta", "1.5"),
    "delta < 0": flex("delta", "-0.01"),
    "delta nan": flex("delta", "nan"),
    "lqr_q = 0": flex("lqr_q", "0.0"),
    "lqr_q < 0": flex("lqr_q", "-1.0"),
    "lqr_r = 0": flex("lqr_r", "0.0"),
    "switch_time < 0": flex("switch_time", "-1.0"),
    "switch_time nan": flex("switch_time", "nan"),
    "switch_time inf": flex("switch_time", "inf"),
    "thrust nan": open_loop("thrust = [0.0, 0.0, nan]"),
    "thrust inf": open_loop("thrust = [inf, 0.0, -10.0]"),
    "f nan": open_loop("f = nan"),
    "f inf": open_loop("f = inf"),
    "f -inf": open_loop("f = -inf"),
    "moment nan": open_loop("moment = [0.0, nan, 0.0]"),
    "moment inf": open_loop("moment = [0.0, 0.0, -inf]"),
}


def test_the_table_has_every_case_of_the_cli_tests():
    assert len(CASES) == 57


@pytest.mark.parametrize("what", list(CASES))
def test_a_bad_file_raises_value_error_with_the_cli_message(cli, tmp_path, what):
    path = tmp_path / "s.toml"
    path.write_text(CASES[what])
    p = cli("simulate", path, "--out", tmp_path / "out.csv", check=False)
    assert p.returncode != 0
    lines = [l for l in p.stderr.splitlines() if "warning:" not in l]
    assert len(lines) == 1, p.stderr
    message = lines[0].removeprefix("tetherquad: error: ")
    with pytest.raises(ValueError) as e:
        tq.Scenario.load(path)
    assert str(e.value) == message
    # from_toml: the same message without the file name.
    with pytest.raises(ValueError) as e:
        tq.Scenario.from_toml(CASES[what])
    assert str(e.value) == message.removeprefix(f"{path}: ")


def test_a_missing_file_is_file_not_found():
    with pytest.raises(FileNotFoundError, match="cannot read"):
        tq.Scenario.load("/nonexistent/s.toml")


def test_with_values_names_the_grid_point_as_the_sweep_does():
    sc = tq.Scenario.load(SCENARIOS / "fig3-taut-n5-T10.toml")
    with pytest.raises(ValueError) as e:
        sc.with_values({"controller.taut.tension": -1.0})
    assert str(e.value) == (
        f"{SCENARIOS / 'fig3-taut-n5-T10.toml'} with controller.taut.tension=-1.0: "
        "[controller.taut] tension: must be > 0, got -1"
    )
    with pytest.raises(ValueError, match="colour"):
        sc.with_values({"tether.colour": 1})
    with pytest.raises(ValueError, match="name is not a table"):
        sc.with_values({"name.x": 1})
    with pytest.raises(TypeError):
        sc.with_values([("controller.taut.kq", 1.0)])
    with pytest.raises(TypeError):
        sc.with_values({"controller.taut.kq": object()})
    with pytest.raises(TypeError):
        sc.with_values({3: 1.0})


def test_from_dict_round_trips_and_checks_types():
    sc = tq.Scenario.load(SCENARIOS / "fig5-flexible-n5.toml")
    d = sc.to_dict()
    assert tq.Scenario.from_dict(d).to_toml() == sc.to_toml()
    # numpy values are taken as their Python values.
    d["initial"]["hanging"] = np.array(d["initial"]["hanging"])
    d["quadrotor"]["mass"] = np.float64(d["quadrotor"]["mass"])
    d["tether"]["links"] = np.int64(5)
    assert tq.Scenario.from_dict(d).to_toml() == sc.to_toml()
    d["quadrotor"]["mass"] = -1.0
    with pytest.raises(ValueError, match=r"\[quadrotor\] mass: must be > 0"):
        tq.Scenario.from_dict(d)
    d["quadrotor"]["mass"] = "heavy"
    with pytest.raises(ValueError) as e:
        tq.Scenario.from_dict(d)
    assert str(e.value).startswith("[quadrotor] mass: invalid type: string"), str(e.value)
    d["quadrotor"]["mass"] = object()
    with pytest.raises(TypeError, match="quadrotor.mass"):
        tq.Scenario.from_dict(d)
    with pytest.raises(TypeError):
        tq.Scenario.from_dict([1, 2])


def test_wrong_arguments_are_python_errors():
    with pytest.raises(TypeError):
        tq.simulate(42)
    with pytest.raises(ValueError):
        tq.simulate(tq.Scenario.shipped("fig2-taut-n1"), record_every=0)
    with pytest.raises(ValueError, match="no shipped scenario"):
        tq.Scenario.shipped("fig9")
    with pytest.raises(ValueError):
        tq.Simulation(tq.Scenario.shipped("fig2-taut-n1")).step(-1)
    with pytest.raises(TypeError):
        tq.Controller(tq.Scenario.shipped("fig2-taut-n1"))(0.0, "state")
