"""Bad input: every bad scenario file of the CLI's table (tests/cli/bad_input.rs)
raises ValueError with the CLI's own one-line message; wrong types and
shapes raise TypeError or ValueError, never crash the interpreter."""

import numpy as np
import pytest

import tetherquad as tq
import tomllib

from conftest import REPO, SCENARIOS, add, with_

def load_cases():
    """The bad files of tests/data/bad-scenarios.toml, the table the CLI's
    tests (tests/cli/bad_input.rs) read too: {what: text}."""
    table = tomllib.loads((REPO / "tests" / "data" / "bad-scenarios.toml").read_text())
    cases = {}
    for c in table["case"]:
        text = (SCENARIOS / c.get("base", "fig2-taut-n1.toml")).read_text()
        for edit in c["edits"]:
            ((op, a),) = edit.items()
            if op == "set":
                text = with_(text, a[0], a[1], a[2])
            elif op == "unset":
                text = with_(text, a[0], a[1], None)
            elif op == "add":
                assert f"[{a[0]}]\n" in text, a
                text = add(text, a[0], a[1])
            elif op == "append":
                text = text + a[0]
            elif op == "replace":
                assert a[0] in text, a
                text = text.replace(a[0], a[1], 1)
            elif op == "text":
                text = a[0]
            else:
                raise AssertionError(f"unknown edit {op}")
        cases[c["what"]] = text
    return cases


CASES = load_cases()


def test_the_table_has_the_cases_of_every_section():
    # The environment's keys (SPEC §6) and the actuator limits are in it.
    assert len(CASES) >= 76
    assert any("anchor.harmonic" in t for t in CASES.values())
    assert "min_thrust nan" in CASES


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
