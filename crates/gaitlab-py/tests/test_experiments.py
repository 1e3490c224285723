"""Experiments from Python, locally and on Ray, against the command line's results.json."""

import json

import pytest

import gaitlab


def results_bytes(folder):
    return (folder / "results.json").read_bytes()


@pytest.fixture(scope="module")
def cli_results(cli, small_config, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "small"
    cli("experiment", str(small_config), "--out", str(out))
    return out


def test_run_experiment_equals_the_cli(cli_results, small_config, tmp_path):
    loaded = gaitlab.run_experiment(small_config, out=tmp_path / "small", jobs=1, quiet=True)
    assert results_bytes(tmp_path / "small") == results_bytes(cli_results)
    assert loaded["results"]["summary"]["runs"] == 2
    assert loaded["meta"]["seed"] == 7 and loaded["config"]["experiment"]["name"] == "small"
    assert len(loaded["returns"]["run"]) == 4  # 2 runs x 2 updates
    assert (tmp_path / "small" / "report.html").exists()
    with pytest.raises(ValueError, match="already holds an experiment"):
        gaitlab.run_experiment(small_config, out=tmp_path / "small", quiet=True)


def test_overrides_reach_the_experiment(small_config, tmp_path):
    loaded = gaitlab.run_experiment(small_config, out=tmp_path / "o", runs=1, updates=1,
                                    quiet=True, **{"gait.flight_time_s": 0.5})
    assert loaded["config"]["gait"]["flight_time_s"] == 0.5
    with pytest.raises(ValueError, match="gait.flight_tim: unknown field"):
        gaitlab.run_experiment(small_config, out=tmp_path / "p", quiet=True,
                               **{"gait.flight_tim": 0.5})
    assert not (tmp_path / "p").exists(), "nothing written for a bad configuration"
    for bad in ({"updates": -1}, {"seed": -1}, {"runs": 1.5}, {"jobs": True}):
        (name, value), = bad.items()
        with pytest.raises(ValueError, match=f"{name} = {value!r}: expected a whole number"):
            gaitlab.run_experiment(small_config, out=tmp_path / "q", quiet=True, **bad)
    assert not (tmp_path / "q").exists(), "nothing written for a bad count"


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_the_ray_runner_equals_the_cli(local_ray, cli_results, small_config, tmp_path):
    import gaitlab.ray

    loaded = gaitlab.ray.run_experiment(small_config, out=tmp_path / "small", quiet=True)
    assert results_bytes(tmp_path / "small") == results_bytes(cli_results)
    assert loaded["meta"]["jobs"] == 2
    for r in range(2):
        assert (tmp_path / "small" / "runs" / f"run-{r:03}.json").exists()


def test_a_four_trial_tune_sweep_runs(local_ray, small_config, tmp_path):
    from ray import tune

    import gaitlab.ray

    best = gaitlab.ray.tune_gait(
        small_config,
        {"gait.flight_time_s": tune.uniform(0.45, 0.75), "robot.pd.kp_v_per_rad": tune.uniform(200, 400)},
        num_samples=4, runs=1, updates=1, out=tmp_path / "tune")
    out = tmp_path / "tune"
    rows = (out / "tune.csv").read_text().splitlines()
    assert len(rows) == 5, rows
    assert best["trials"] == 4 and best["scored"] == 4
    # the first trial is the configuration's own settings (the thesis's tau_f and K_p)
    assert best["baseline"]["params"] == {"gait.flight_time_s": 0.6, "robot.pd.kp_v_per_rad": 300.0}
    assert best["score"] >= best["baseline"]["score"]
    assert 0.45 <= best["params"]["gait.flight_time_s"] <= 0.75
    assert json.loads((out / "best.json").read_text())["score"] == best["score"]
    assert (out / "best-returns.svg").read_text().startswith("<svg")
    trial = gaitlab.load_results(best["folder"])
    assert trial["config"]["gait"]["flight_time_s"] == best["params"]["gait.flight_time_s"]
    assert trial["results"]["summary"]["final_deterministic_return"] == best["score"]
    with pytest.raises(ValueError, match="gait.flight: unknown field"):
        gaitlab.ray.tune_gait(small_config, {"gait.flight": tune.uniform(0.4, 0.5)},
                              out=tmp_path / "bad")
