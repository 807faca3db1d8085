#!/usr/bin/env bash
# GPU benchmark suite, run on the device machine from the repository root: bash benchmarks/gpu_suite.sh PART
# Each benchmark's JSON line goes to $OUT/results.jsonl (tagged with the suite step), stderr to $OUT/log.txt.
# Part bench: env and train at 4096 envs (and the same for the code in .before/, an older commit's src and
# benchmarks, when present), the physics kernel profile, 8192 and 16384 envs, then solver-option sweeps.
# env.py also reports sim.step() alone and the host syncs of one env step.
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

before() {  # before NAME TIMEOUT_S SCRIPT ARGS...: a benchmark of the code in .before/ (an older commit's src)
  local name=$1 limit=$2; shift 2
  step "$name" "$limit" env PYTHONPATH="${SITE:-/tmp/site}:$PWD/.before/src" python ".before/$@"
}

case "${1:-}" in
  bench)  # env and train at 4096 (this code, then the code in .before/), the physics profile, 16384 and 8192
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$OUT/log.txt"
    step env_4096 300 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 300
    step train_4096 90 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0
    [ -d .before/src ] && before before_env_4096 80 benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 150
    [ -d .before/src ] && before before_train_4096 80 benchmarks/train.py --num-envs 4096 --iterations 3 --warmup 1 --device cuda:0
    step profile_4096 60 python benchmarks/physics_profile.py --num-envs 4096 --device cuda:0 --steps 20
    for n in 16384 8192; do
      step "env_$n" 70 python benchmarks/env.py --task $TASK --num-envs $n --device cuda:0 --steps 100
      step "train_$n" 80 python benchmarks/train.py --num-envs $n --iterations 3 --warmup 1 --device cuda:0
    done
    physics_sweep broadphase_sap_tile --mjw-option broadphase=1
    physics_sweep tolerance_1e-4 --solver-option tolerance=1e-4
    ;;
  *)
    echo "usage: bash benchmarks/gpu_suite.sh bench" >&2; exit 2 ;;
esac
