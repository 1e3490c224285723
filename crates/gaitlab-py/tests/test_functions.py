"""The command line's functions: each equals the command's output."""

import json
import tomllib

import numpy as np
import pytest
from conftest import ROOT

import gaitlab

VOLATILE = ("wall_time_s", "real_time_factor")


def test_simulate_equals_the_cli_json(cli):
    ours = gaitlab.simulate(trajectory=False)
    theirs = json.loads(cli("simulate", "--json"))
    for key in VOLATILE:
        ours.pop(key), theirs.pop(key)
    assert ours == theirs
    assert 0.1 < ours["mean_velocity"] < 0.13  # the thesis's walk: 0.118 m/s


def test_simulate_with_overrides_equals_the_cli_flags(cli):
    ours = gaitlab.simulate(policy={"phi_l": 0.6, "phi_t": -0.2}, episode={"duration_s": 4.0})
    theirs = json.loads(cli("simulate", "--json", "--phi-l", "0.6", "--phi-t", "-0.2", "--duration", "4"))
    assert ours["mean_velocity"] == theirs["mean_velocity"]
    assert ours["mean_power"] == theirs["mean_power"]
    t = ours["trajectory"]
    assert t["t"][0] == 0.0 and t["t"][-1] == pytest.approx(4.0, abs=0.02)
    assert {"x", "z", "x_dot"} <= set(t)
    assert set(ours["events"]) >= {"cycle", "leg", "liftoff_s", "touchdown_s"}


def test_gait_and_maxplus_equal_the_cli(cli):
    assert gaitlab.gait("tetrapod", cycles=2) == json.loads(
        cli("gait", "--gait", "tetrapod", "--cycles", "2", "--json"))
    e = gaitlab.maxplus.eigen([[3, 7], [2, 4]])
    assert e["cycle_time"] == 4.5 and list(e["eigenvalue"]) == [4.5, 4.5]
    star = gaitlab.maxplus.star([[None, 1], [-2, -np.inf]])
    assert star.tolist() == [[0.0, 1.0], [-2.0, 0.0]]
    product = gaitlab.maxplus.mul([[0, None]], [[1], [2]])
    assert product.tolist() == [[1.0]]


def test_errors_carry_the_cli_messages():
    with pytest.raises(ValueError, match="positive weight"):
        gaitlab.maxplus.star([[1]])
    with pytest.raises(ValueError, match="--gait"):
        gaitlab.gait("hopscotch")
    with pytest.raises(ValueError, match="unknown key polcy"):
        gaitlab.simulate(polcy={"phi_l": 0.5})
    with pytest.raises(ValueError, match="cycles = -1: expected a whole number"):
        gaitlab.gait("tripod", cycles=-1)


def test_resolve_config_equals_the_cli_and_takes_overrides(cli):
    ours = gaitlab.resolve_config(ROOT / "configs" / "exp1-flat.toml")
    printed = cli("config", str(ROOT / "configs" / "exp1-flat.toml"))
    assert ours == tomllib.loads(printed)
    assert ours["experiment"]["runs"] == 30 and ours["learner"]["kind"] == "bayes"
    assert ours["experiment"]["landscape"].endswith("configs/landscape/exp1-flat.json")
    changed = gaitlab.resolve_config(ROOT / "configs" / "exp1-flat.toml", experiment={"runs": 3})
    assert changed["experiment"]["runs"] == 3
    assert gaitlab.resolve_config("Zebro-v0")["episode"]["duration_s"] == 16.0
    with pytest.raises(ValueError, match="experiment.runs = 0"):
        gaitlab.resolve_config(ROOT / "configs" / "exp1-flat.toml", experiment={"runs": 0})
