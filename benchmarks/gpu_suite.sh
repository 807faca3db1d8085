#!/usr/bin/env bash
# GPU benchmark suite, run on the device machine from the repository root: bash benchmarks/gpu_suite.sh PART
# Each benchmark's JSON line goes to $OUT/results.jsonl (tagged with the suite step), stderr to $OUT/log.txt.
# Parts: before (physics, its profile, env and train at 4096, solver-option sweep), after (env and train at 4096,
# 8192, 16384; env.py also reports sim.step() alone and the host syncs).
set -uo pipefail
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
export PYTHONPATH="${PYTHONPATH:+$PYTHONPATH:}$PWD/src" PYTHONUNBUFFERED=1
TASK=TacLoco-Go2-WX250s-Tactile-v0

step() {  # step NAME TIMEOUT_S COMMAND...
  local name=$1 limit=$2; shift 2
  local start=$SECONDS
  echo "== $name: $*" >> "$OUT/log.txt"
  timeout "$limit" "$@" > "$OUT/.stdout" 2>> "$OUT/log.txt"
  local rc=$?
  local line
  line=$(tail -1 "$OUT/.stdout" | grep '^{' || true)
  rm -f "$OUT/.stdout"
  echo "{\"step\": \"$name\", \"rc\": $rc, \"wall_s\": $((SECONDS - start)), \"result\": ${line:-null}}" >> "$OUT/results.jsonl"
  echo "$name rc=$rc $((SECONDS - start)) s"
}

physics_sweep() {  # physics_sweep NAME ARGS...
  local name=$1; shift
  step "sweep_$name" 150 python benchmarks/physics.py --num-envs 4096 --steps 200 --device cuda:0 --tactile "$@"
}

case "${1:-}" in
  before)  # the code as it is: physics, its kernel profile, env and training at 4096 envs, then option sweeps
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$OUT/log.txt"
    step physics_4096 360 python benchmarks/physics.py --num-envs 4096 --steps 300 --device cuda:0 --tactile
    step profile_4096 120 python benchmarks/physics_profile.py --num-envs 4096 --device cuda:0 --steps 20
    step env_4096 150 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 200
    step train_4096 180 python benchmarks/train.py --num-envs 4096 --iterations 4 --warmup 1 --device cuda:0
    physics_sweep broadphase_sap_tile --mjw-option broadphase=1
    physics_sweep tolerance_1e-4 --solver-option tolerance=1e-4
    physics_sweep ls_tolerance_0.1 --solver-option ls_tolerance=0.1
    physics_sweep ccd_iterations_10 --solver-option ccd_iterations=10
    physics_sweep contact_gap_0.002 --physics contact_gap=0.002
    physics_sweep solver_cg --solver-option solver='"cg"'
    physics_sweep broadphase_sap_segmented --mjw-option broadphase=2
    physics_sweep integrator_euler --solver-option integrator='"euler"'
    ;;
  after)  # env and training at 4096, then the 8192 and 16384 rows
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$OUT/log.txt"
    step env_4096 360 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 300
    step train_4096 200 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0
    for n in 8192 16384; do
      step "env_$n" 150 python benchmarks/env.py --task $TASK --num-envs $n --device cuda:0 --steps 200
      step "train_$n" 200 python benchmarks/train.py --num-envs $n --iterations 4 --warmup 1 --device cuda:0
    done
    ;;
  *)
    echo "usage: bash benchmarks/gpu_suite.sh before|after" >&2; exit 2 ;;
esac
