"""The examples in examples/python run, and the CMA-ES one improves the return."""

import importlib.util
import subprocess
import sys

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cmaes_through_zebro_env_improves_the_return():
    r = load("cmaes_angles").optimise(generations=5, seed=1)
    assert r["final"] > r["initial"] + 0.1, r
    assert r["episodes"] == 5 * 6


def test_reinforce_runs_on_the_vector_env():
    done = subprocess.run([sys.executable, str(EXAMPLES / "reinforce_numpy.py"), "--iterations", "2",
                           "--num-envs", "4"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "8 episodes" in done.stdout
