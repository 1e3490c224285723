"""The thesis's outer loop (Section 4-1), never run there: Ray Tune over the gait's timing
and the tracker's gains, each trial a whole experiment of the inner learner (the
configuration's: Bayesian optimisation over the angles, configs/exp1-flat.toml). Needs
pip install "ray[tune]".

    python examples/python/tune_sweep.py [--samples 8] [--runs 2] [--updates 5] [--out runs/tune-exp1]
"""

import argparse
from pathlib import Path

from ray import tune

import gaitlab.ray

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "exp1-flat.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--updates", type=int, default=5)
    parser.add_argument("--out", default="runs/tune-exp1")
    args = parser.parse_args()
    space = {
        "gait.flight_time_s": tune.uniform(0.4, 0.8),        # tau_f (Table 5-1: 0.6 s)
        "gait.double_stance_s": tune.uniform(0.1, 0.3),      # tau_Delta (0.2 s)
        "robot.pd.kp_v_per_rad": tune.loguniform(150, 600),  # K_p (Table 4-6: 300 V/rad)
        "robot.pd.kd_v_s_per_rad": tune.loguniform(5, 20),   # K_d (10 V s/rad)
    }
    best = gaitlab.ray.tune_gait(CONFIG, space, num_samples=args.samples, runs=args.runs,
                                 updates=args.updates, out=args.out)
    print(f"best of {best['trials']} trials: score {best['score']:.4f} with {best['params']}; "
          f"{args.out}/report.html")


if __name__ == "__main__":
    main()
