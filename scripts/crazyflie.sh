#!/usr/bin/env bash
# Regenerate docs/crazyflie.md's comparison (its section "The comparison", and docs/figures/crazyflie_*.png):
# every Crazyflie firmware controller and every bioquad pair in the firmware's controller slot on the four
# Crazyflie scenarios and under examples/campaigns/crazyflie.toml (about 4 minutes on two cores, run at
# low priority). Needs a build with the Crazyflie firmware (docs/crazyflie.md); builds bioquad_sim and
# bioquad_campaign there. Extra arguments go to scripts/crazyflie_doc.py (e.g. --jobs 1).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build/release}"
[[ $# -gt 0 ]] && shift
cmake --build "$build" -j2 --target bioquad_sim bioquad_campaign
python=python3
if [ -x .venv/bin/python ]; then python=.venv/bin/python; fi  # scripts/setup.sh: matplotlib
exec nice -n 10 "$python" scripts/crazyflie_doc.py --sim "$build/apps/bioquad_sim" \
  --campaign "$build/apps/bioquad_campaign" "$@"
