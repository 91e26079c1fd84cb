#!/usr/bin/env bash
# Time two installs of mdrlt side by side (e.g. two MuJoCo versions): the same benchmark under
# both at the same time, one per core, so both see the same load; then the policy and the env
# bench one after the other.
# Writes each benchmark's JSON under OUT and prints one JSON object of the headline numbers.
# Usage: bash scripts/bench_side_by_side.sh OLD_PYTHON OLD_CHECKOUT NEW_PYTHON NEW_CHECKOUT OUT
#   e.g. git worktree add ../old bc19bf9 && python3 -m venv ../old/.venv &&
#        ../old/.venv/bin/pip install torch==2.13.0 && ../old/.venv/bin/pip install -e ../old
#        bash scripts/bench_side_by_side.sh ../old/.venv/bin/python ../old .venv/bin/python . runs/side
set -euo pipefail
[ $# -eq 5 ] || { echo "usage: $0 OLD_PYTHON OLD_CHECKOUT NEW_PYTHON NEW_CHECKOUT OUT" >&2; exit 2; }
for py in "$1" "$3"; do [ -x "$py" ] || { echo "$py: not an executable python" >&2; exit 2; }; done
for co in "$2" "$4"; do [ -f "$co/scripts/bench_sim.py" ] || { echo "$co: not an mdrlt checkout" >&2; exit 2; }; done
OLD_PY=$(realpath -s "$1"); OLD=$(realpath "$2"); NEW_PY=$(realpath -s "$3"); NEW=$(realpath "$4")  # -s: a venv's python is a symlink
mkdir -p "$5"; OUT=$(realpath "$5")
ANCHORS=$(realpath "$NEW/../shared/anchor-contours" 2>/dev/null || true)
[ -f "$ANCHORS/pts_3.npz" ] || { echo "needs ../shared/anchor-contours beside $NEW" >&2; exit 2; }
export MUJOCO_GL="${MUJOCO_GL:-egl}"
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT  # a failed side stops the other too
old() { local tag=$1; shift; (cd "$OLD" && MDRLT_CACHE="$OUT/cache_old_$tag" PYTHONPATH="$OLD:$OLD/scripts" "$OLD_PY" "$@"); }
new() { local tag=$1; shift; (cd "$NEW" && MDRLT_CACHE="$OUT/cache_new_$tag" PYTHONPATH="$NEW:$NEW/scripts" "$NEW_PY" "$@"); }
both() {  # NAME ARGS...: old and new at once, one per core (@SIDE@ in ARGS: old / new);
          # stops with exit 2 if either fails
  local name=$1; shift
  echo "[side by side] $name" >&2
  old "$name" "${@//@SIDE@/old}" > "$OUT/${name}_old.json" 2> "$OUT/${name}_old.err" & local a=$!
  new "$name" "${@//@SIDE@/new}" > "$OUT/${name}_new.json" 2> "$OUT/${name}_new.err" & local b=$!
  wait $a || { echo "$name failed under the old install: see $OUT/${name}_old.err" >&2; exit 2; }
  wait $b || { echo "$name failed under the new install: see $OUT/${name}_new.err" >&2; exit 2; }
}
ENV=(scripts/bench_env.py --repeats 3 --episodes 3 --contour "$ANCHORS/pts_3.npz" --pinch 53.1 52.0)
both sim scripts/bench_sim.py --repeats 3
both policy scripts/profile_training.py
both env "${ENV[@]}"
both method -m mdrlt reproduce --contours "$ANCHORS/pts_21.npz" --methods ntb sfp sdrlt \
  --trials 10 --workers 1 --out "$OUT/method_@SIDE@" --json
echo "[alone] policy, env" >&2
for side in new old; do
  $side policy scripts/profile_training.py > "$OUT/policy_${side}_alone.json"
  $side env "${ENV[@]}" > "$OUT/env_${side}_alone.json"
done 2>> "$OUT/alone.err"
"$NEW_PY" - "$OUT" <<'PY'
import json, sys
from pathlib import Path
out = Path(sys.argv[1])
def read(name):
    return json.loads((out / f"{name}.json").read_text())
row = {}
for side in ("old", "new"):
    sim, pol, env = read(f"sim_{side}"), read(f"policy_{side}"), read(f"env_{side}")
    row[side] = dict(
        bare_steps_per_s=sim["sheet_25"]["bare_steps_per_s"],
        cut_steps_per_s=sim["sheet_25"]["cut_steps_per_s"],
        policy_wall_s=pol["wall_s"], policy_physics_s=pol["seconds"]["physics"],
        policy_score_mm2=pol["last_mean_score_mm2"],
        env_steps_per_s_with_resets=env["env_steps_per_s_with_resets"],
        policy_wall_s_alone=read(f"policy_{side}_alone")["wall_s"],
        env_steps_per_s_with_resets_alone=read(f"env_{side}_alone")["env_steps_per_s_with_resets"])
    for m in ("ntb", "sfp", "sdrlt"):
        r = json.loads((out / f"method_{side}/contours/pts_21/{m}.json").read_text())
        row[side][f"{m}_cpu_s"] = r["cpu_s"]
        row[side][f"{m}_mean_mm2"] = r["mean_symmetric_difference_mm2"]
print(json.dumps(row))
PY
