#!/usr/bin/env bash
# Time two installs of mdrlt side by side (e.g. two MuJoCo versions): the same benchmark under
# both at the same time, one per core, so both see the same load; then one after the other.
# Writes each benchmark's JSON under OUT and prints one JSON object of the headline numbers.
# Usage: bash scripts/bench_side_by_side.sh OLD_PYTHON OLD_CHECKOUT NEW_PYTHON NEW_CHECKOUT OUT
#   e.g. git worktree add ../old bc19bf9 && python3 -m venv ../old/.venv &&
#        ../old/.venv/bin/pip install torch==2.13.0 && ../old/.venv/bin/pip install -e ../old
#        bash scripts/bench_side_by_side.sh ../old/.venv/bin/python ../old .venv/bin/python . runs/side
set -euo pipefail
[ $# -eq 5 ] || { echo "usage: $0 OLD_PYTHON OLD_CHECKOUT NEW_PYTHON NEW_CHECKOUT OUT" >&2; exit 2; }
OLD_PY=$(realpath "$1"); OLD=$(realpath "$2"); NEW_PY=$(realpath "$3"); NEW=$(realpath "$4")
mkdir -p "$5"; OUT=$(realpath "$5")
ANCHORS=$(realpath "$NEW/../shared/anchor-contours" 2>/dev/null || true)
[ -f "$ANCHORS/pts_3.npz" ] || { echo "needs ../shared/anchor-contours beside $NEW" >&2; exit 2; }
export MUJOCO_GL="${MUJOCO_GL:-egl}"
old() { local tag=$1; shift; (cd "$OLD" && MDRLT_CACHE="$OUT/cache_old_$tag" PYTHONPATH="$OLD:$OLD/scripts" "$OLD_PY" "$@"); }
new() { local tag=$1; shift; (cd "$NEW" && MDRLT_CACHE="$OUT/cache_new_$tag" PYTHONPATH="$NEW:$NEW/scripts" "$NEW_PY" "$@"); }
both() {  # NAME ARGS...: old and new at once, one per core
  local name=$1; shift
  echo "[side by side] $name" >&2
  old "$name" "$@" > "$OUT/${name}_old.json" 2> "$OUT/${name}_old.err" &
  new "$name" "$@" > "$OUT/${name}_new.json" 2> "$OUT/${name}_new.err" &
  wait
}
ENV=(scripts/bench_env.py --repeats 3 --episodes 3 --contour "$ANCHORS/pts_3.npz" --pinch 53.1 52.0)
both sim scripts/bench_sim.py --repeats 3
both policy scripts/profile_training.py
both env "${ENV[@]}"
echo "[side by side] NTB, SFP, SDRLT on pts_21" >&2
for side in old new; do
  $side method -m mdrlt reproduce --contours "$ANCHORS/pts_21.npz" --methods ntb sfp sdrlt \
    --trials 10 --workers 1 --out "$OUT/method_$side" > "$OUT/method_$side.log" 2>&1 &
done
wait
echo "[alone] policy, env" >&2
new policy scripts/profile_training.py > "$OUT/policy_new_alone.json" 2>/dev/null
for side in new old; do $side env "${ENV[@]}" > "$OUT/env_${side}_alone.json" 2>/dev/null; done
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
        env_steps_per_s_with_resets_alone=read(f"env_{side}_alone")["env_steps_per_s_with_resets"])
    for m in ("ntb", "sfp", "sdrlt"):
        r = json.loads((out / f"method_{side}/contours/pts_21/{m}.json").read_text())
        row[side][f"{m}_cpu_s"] = r["cpu_s"]
        row[side][f"{m}_mean_mm2"] = r["mean_symmetric_difference_mm2"]
row["new"]["policy_wall_s_alone"] = read("policy_new_alone")["wall_s"]
print(json.dumps(row))
PY
