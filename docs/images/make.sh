#!/usr/bin/env bash
# Regenerates every image of README.md and docs/ from the current code, each from the run
# the page quotes:
#   tracking.svg, report-animation.png   gaitlab simulate --out (the thesis's walk), its report
#                                        in headless Chromium
#   gait-switching.png                   gaitlab simulate --config configs/gait-switching.toml
#   python-frame.png                     gaitlab/Zebro-v0 rendered at t = 4 s (needs the Python
#                                        package: pip install ./crates/gaitlab-py)
#   exp1-landscape-paths.png             the main job's report (runs/exp1-flat; run if missing)
#   compare-episodes.png                 gaitlab compare configs/exp1-flat.toml --runs 10 --budget 60
#   pareto-power.png                     gaitlab pareto configs/exp1-weighted.toml --runs 10
# The last two take about 15 and 25 minutes on two cores; `--quick` skips them (and the main
# job, when runs/exp1-flat is missing).
#   docs/images/make.sh [--quick]      (PYTHON: the interpreter with the package, default python3)
set -euo pipefail
cd "$(dirname "$0")/../.."
quick=${1:-}
images=docs/images
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release -p gaitlab --quiet
gaitlab=${CARGO_TARGET_DIR:-target}/release/gaitlab
python=${PYTHON:-python3}

"$gaitlab" simulate --out "$work/walk" > /dev/null
cp "$work/walk/tracking.svg" "$images/tracking.svg"
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1100,1300 \
  --virtual-time-budget=3000 --screenshot="$PWD/$images/report-animation.png" \
  "file://$work/walk/report.html" 2> /dev/null

"$gaitlab" simulate --config configs/gait-switching.toml --out "$work/switching" > /dev/null
"$gaitlab" report "$work/switching" --png > /dev/null
cp "$work/switching/gait.png" "$images/gait-switching.png"

if "$python" -c "import gaitlab" 2> /dev/null; then
  "$python" - "$images/python-frame.png" <<'PY'
import sys
import gymnasium as gym
import gaitlab  # noqa: F401
env = gym.make("gaitlab/Zebro-v0", render_mode="rgb_array", episode={"duration_s": 4.0})
env.reset(seed=0)
done = False
while not done:
    *_, terminated, truncated, _ = env.step([0.4, -0.4])
    done = terminated or truncated
frame = env.render()
from PIL import Image  # (moviepy's dependency, installed with the tests' packages)
Image.fromarray(frame).save(sys.argv[1])
PY
else
  echo "python-frame.png kept: the gaitlab Python package is not installed" >&2
fi

if [ ! -f runs/exp1-flat/results.json ] && [ "$quick" != "--quick" ]; then
  "$gaitlab" experiment configs/exp1-flat.toml > /dev/null
fi
if [ -f runs/exp1-flat/results.json ]; then
  "$gaitlab" report runs/exp1-flat --png > /dev/null
  cp runs/exp1-flat/landscape-return.png "$images/exp1-landscape-paths.png"
fi

if [ "$quick" != "--quick" ]; then
  "$gaitlab" compare configs/exp1-flat.toml --runs 10 --budget 60 --png --out "$work/compare" > /dev/null
  cp "$work/compare/compare-episodes.png" "$images/compare-episodes.png"
  "$gaitlab" pareto configs/exp1-weighted.toml --runs 10 --png --out "$work/pareto" > /dev/null
  cp "$work/pareto/pareto-power.png" "$images/pareto-power.png"
fi
echo "images written to $images"
