#!/usr/bin/env bash
# The GPU session plan, run on the device machine from the repository root.
#
#   bash benchmarks/gpu_suite.sh start WAIT_S   # launch the plan in the background (setsid), wait, collect
#   PLAN=repro TASKS="tac_loco tac_loco_proprio" REPRO_MIN=8 RUN=short_s0 bash benchmarks/gpu_suite.sh start WAIT_S
#   bash benchmarks/gpu_suite.sh wait WAIT_S    # wait until the plan ends or WAIT_S pass, collect (its RUN's runs)
#   bash benchmarks/gpu_suite.sh stop           # stop the training step cleanly (SIGINT), collect
#   RUN=short_s0 bash benchmarks/gpu_suite.sh unpack FILES_AT   # here: what a call brought back, into the repository
#
# Plans can share the one GPU side by side, each in its own folder (S=/tmp/<name>; a start refuses only while a plan
# runs in its own folder); a wait or stop with that S= collects that folder's results and RUN's runs (the RUN its
# plan started with unless one is given) into $OUT, which each collect empties first: one folder a call.
#
# A start refuses while a plan still runs in $S; a start after a finished plan on the same machine continues each run
# from that plan's newest checkpoint where it is ahead of the tree's (the tree is re-sent with each call, its
# runs/ as of the last unpack here), so consecutive short plans need no unpack between them.
# The plan outlives each device call (a call is at most 10 minutes; the machine stays while calls follow each
# other), so the GPU never idles between calls. Each benchmark's JSON line goes to $S/results.jsonl, tagged with its
# step; stderr goes to $S/log.txt. Collecting fills $OUT within one call's limits (8 files, 60 MiB), in order:
# results.jsonl, log.txt, the evaluations, per training run (newest first) <task>.tar (its stdout, events, exported
# policy, config) and its latest checkpoint without env state (tac_loco.rl.slim), files over 15 MiB (a long run's
# tar too) in parts
# (cat <name>.part.* > <name>); what does not fit is named in progress.txt and comes with a later call.
# .before/ holds an older commit's src and benchmarks for the before/after pairs.
# PLAN=plan (the default): PLAN=bench (the benchmarks before and after, the CUDA-only tests, the physics sweep),
# then a soak beside short training runs. PLAN=repro: the reproduction runs
# (schedule=short, docs/results.md), each task for REPRO_MIN minutes, continuing runs/<task>/<RUN>/model_<it>.pt
# (a slim checkpoint: train.fresh_envs=true) when the repository holds one, to the schedule's 2000 iterations or
# REPRO_TOTAL: a continuation past the schedule (its ramps stay at their end values), e.g. REPRO_TOTAL=3000
# RUN=continued_s0 once `git show <commit>:runs/<task>/short_s0/model_1999.pt >
# runs/<task>/continued_s0/model_1999.pt` brought a finished run's final checkpoint back under its own run name
# (the evaluation then waits for iteration REPRO_TOTAL - 1). PLAN=eval: evaluate.py on each task's exported policy
# (a repro's earlier in the same plan, else runs/<task>/<RUN>/exported/policy.pt, else the shipped
# policies/<task>/policy.pt; EPISODES rollouts, 8000), and for the GENERALISE tasks the SCENARIOS too
# (an unseen object by name, push: extra 5.6 N pushes); summaries and plots come back in eval.tar. EVAL_PHYSICS
# (FIELD=VALUE words, empty by default) evaluates under those PhysicsCfg fields, e.g. "iterations=10" for a run
# trained before the cap became 7, so its row is measured in the physics it learnt in. PLAN may list
# several, run in order in one background process (PLAN="bench repro"); an unknown name fails the start at once.
# A task that a repro earlier in the plan trained but did not finish is not evaluated (EVAL_UNFINISHED=1 evaluates it).
# PLAN=latent: one training checkpoint (LATENT_POLICY, a model_<it>.pt in the tree, e.g. brought back with `git show`)
# of LATENT_TASK (default tac_loco; not TASKS, so that a repro of other tasks can share the plan) evaluated through
# each LATENTS encoder (default "history privileged": the deployment path and its teacher, the privileged encoder;
# EPISODES rollouts, EVAL_PHYSICS as PLAN=eval's), so the pair tells what the history encoder costs; eval.tar brings
# back eval_<task>_latent_<latent>/. LATENT_SCENARIO (default base, the training object; or one of SCENARIOS' kinds:
# sphere, strawberry, push) evaluates the pair in that scenario instead (eval_<task>_latent_<latent>_<scenario>/),
# e.g. whether the teacher holds under the extra pushes as often as its student.
# PLAN=sweep: benchmarks/physics.py (tactile scene, 4096 envs, its grasp drift and hold beside the speed) for each
# SWEEP option: default, physics:FIELD=VALUE (a PhysicsCfg field), solver:KEY=VALUE (a SolverMuJoCo keyword),
# mjw:KEY=VALUE (a MuJoCo Warp opt field); PLAN=bench ends with it.
# PLAN=solver: the solver's iteration cap in the env itself, per SOLVER_SWEEP option (default, physics:FIELD=VALUE;
# default "default physics:iterations=10 physics:iterations=5"): benchmarks/solver_iterations.py (how many iterations
# the worlds take under policies/tac_loco, so how long the GPU's capture_while loop runs), benchmarks/env.py
# --cuda-graph (the replayed env step's speed) and, but for default, evaluate.py of policies/tac_loco with the option
# (EPISODES rollouts; eval.tar as results/<RUN>/solver_<option>/): whether the cap's speed costs any grasps.
# PLAN=scaling (issue 16): the graphed training benchmark under torchrun (python -m torch.distributed.run
# --standalone) on each SCALING_RANKS count of GPUs (default "1 2 4 8"; a count above the machine's is skipped and
# named in progress.txt), SCALING_ENVS envs per rank (default 4096); suite_report.py tables each count's scaling
# efficiency against the one-rank line. For the training comparison, a repro on several ranks: REPRO_RANKS (default
# 1) launches train.py under torchrun on that many GPUs, REPRO_ENVS (default: train.py's 4096) envs per rank, the
# update eager (train.cuda_graph_update refuses several ranks); e.g. REPRO_RANKS=2 REPRO_ENVS=2048 RUN=scale_k2
# against REPRO_RANKS=1 REPRO_ENVS=4096 RUN=scale_k1, then training_curve.py --scaling on both runs.
# REPRO_OVERRIDES: Hydra overrides every repro's train.py gets on top (words without spaces), e.g.
# REPRO_OVERRIDES=agent.algorithm.action_bound_coef=0.01 RUN=bound_s0 for a variant of a run under its own name.
# PLAN=managers: env.graph_managers (the managers after the physics replayed as one CUDA graph, the physics as its
# own Warp graph): its CUDA tests with the whole-step replay's, benchmarks/env.py eager, with it and replayed whole in
# one process (tactile task, then Go2 alone), and benchmarks/train.py eager beside --graph-managers at 4096 envs.
# PLAN=soak: benchmarks/soak.py alone, 100 M env-steps at 4096 envs or SOAK_MIN minutes (docs/reliability.md).
# PLAN=share: SHARE_K (default "1 2 3") graphed training benchmarks at once on the one GPU; with a gain,
# REPRO_PARALLEL=1 trains a repro's TASKS at once (auto: when a PLAN=share earlier in the plan gained >= 15 %).
# PLAN=profile: the tactile env step's kernel profiles at 4096 envs, each its own process (physics_profile.py):
# eager, with env.compile_managers, replayed as one CUDA graph, the physics alone's and the captured training
# rollout's; where the managers' time goes, why the compiled step was slower on an H200, whether the physics runs
# slower inside the env's graph, and what the policy side adds to a rollout step; env_physics: the physics alone of
# the env's simulation after warm-up steps; conditional (not in the default): whether the profiles record the kernels
# inside a wp.capture_while loop (the node MuJoCo Warp's solver iterates in); managers (not in the default): the env
# step with env.graph_managers. PROFILES (default "eager compiled graph
# physics env_physics rollout") picks them, PROFILE_ENVS (default 4096) sets their env count.
# PLAN=update: train.cuda_graph_update (the PPO update replayed as one CUDA graph): its CUDA test, then graphed
# training at 4096 envs without and with it (and with TF32 too), and with it at 16384; when its test and the graphed
# 4096-env training pass, a later repro in the same plan trains with train.cuda_graph_update=true (UPDATE_GRAPH=auto,
# the default; true or false force it). UPDATE_BENCH (default "base tf32 16384") picks the other benchmarks: the
# 4096-env one without it, with TF32 too, at 16384 envs; tf32_16384: at 16384 envs with TF32 (the configuration of
# issue 12's 350,000 figure); cap10: with TF32 at the solver cap of 10 (the physics of the runs before 2026-12-22),
# the before of the cap's training figure on the same GPU.
# PLAN=graphtests: only the CUDA tests of both graphs (the captured rollout and env step, the replayed update); when
# they pass, a later repro of the plan, or of a later plan started on the same machine, trains with both
# (CUDA_GRAPH=auto and UPDATE_GRAPH=auto, the defaults).
# PLAN=compile: env.compile_managers (torch.compile of the pure-torch managers): its tests, benchmarks/env.py eager,
# compiled and compiled-and-replayed in one process, graphed training at 4096 envs without and with it, and at 16384.
# PLAN=graph: the captured CUDA graphs (tac_loco.utils.cuda_graph): their CUDA tests, then env.py --cuda-graph
# (eager and replayed env step in one process), the env step's kernel profile eager and replayed
# (physics_profile.py --env), the captured training rollout's (--rollout), and train.py eager beside --cuda-graph
# (and with --tf32), both tasks; when its tests and the graphed training benchmark pass, a later repro in the same
# plan trains with train.cuda_graph=true (CUDA_GRAPH=auto, the default; true or false force it).
# The Warp kernel cache comes back once (kernel_cache.tgz.part.*, when under 45 MiB); carried back in .kernel_cache/
# (git-ignored) on a later lease's start call, it spares that machine the first compile. benchmarks/precompile_cuda.py
# writes the same parts on a machine without a GPU.
set -uo pipefail
S=${S:-/tmp/session}
OUT=${OUT:-/tmp/out}
TRAIN_MIN=${TRAIN_MIN:-3}
SOAK_MIN=${SOAK_MIN:-5}
GO2_MIN=${GO2_MIN:-2}
REPRO_MIN=${REPRO_MIN:-8}
REPRO_TOTAL=${REPRO_TOTAL:-}  # the iterations each run trains to; empty: schedule=short's
EVAL_MIN=${EVAL_MIN:-8}
EPISODES=${EPISODES:-8000}
CUDA_GRAPH=${CUDA_GRAPH:-auto}
UPDATE_GRAPH=${UPDATE_GRAPH:-auto}
PROFILES=${PROFILES:-eager compiled graph physics env_physics rollout}  # PLAN=profile's, in order
PROFILE_ENVS=${PROFILE_ENVS:-4096}  # PLAN=profile's env count
SWEEP=${SWEEP:-default physics:iterations=5 physics:ls_iterations=5 solver:tolerance=1e-4 solver:solver=cg}
SOLVER_SWEEP=${SOLVER_SWEEP:-default physics:iterations=10 physics:iterations=5}  # PLAN=solver's options
SCALING_RANKS=${SCALING_RANKS:-1 2 4 8}  # PLAN=scaling's rank counts
SCALING_ENVS=${SCALING_ENVS:-4096}  # PLAN=scaling's envs per rank
REPRO_RANKS=${REPRO_RANKS:-1}  # repro's ranks (torchrun above 1)
REPRO_ENVS=${REPRO_ENVS:-}  # repro's envs per rank; empty: train.py's default
REPRO_OVERRIDES=${REPRO_OVERRIDES:-}  # repro's extra train.py overrides, e.g. agent.algorithm.action_bound_coef=0.01
UPDATE_BENCH=${UPDATE_BENCH:-base tf32 16384}  # PLAN=update's benchmarks beside the graphed 4096-env one
SCENARIOS=${SCENARIOS:-sphere strawberry push}
TASKS=${TASKS:-tac_loco}
GENERALISE=${GENERALISE:-tac_loco tac_loco_proprio}
EVAL_PHYSICS=${EVAL_PHYSICS:-}  # PLAN=eval: PhysicsCfg FIELD=VALUE words every evaluation runs under
EVAL_BASE=${EVAL_BASE:-1}  # PLAN=eval: 0 evaluates only the GENERALISE tasks' SCENARIOS (the base done earlier)
LATENT_POLICY=${LATENT_POLICY:-}  # PLAN=latent's checkpoint, a path in the tree
LATENTS=${LATENTS:-history privileged}  # PLAN=latent's encoders, in order
LATENT_TASK=${LATENT_TASK:-tac_loco}  # PLAN=latent's task
LATENT_SCENARIO=${LATENT_SCENARIO:-base}  # PLAN=latent's scenario: base, sphere, strawberry or push
RUN_GIVEN=${RUN:+1}  # wait and stop collect the runs of the plan's RUN (kept in $S/run) unless RUN is given
RUN=${RUN:-gpu_$(date +%m%d)}
# to the plan
export S TRAIN_MIN SOAK_MIN GO2_MIN REPRO_MIN REPRO_TOTAL EVAL_MIN EPISODES SCENARIOS TASKS GENERALISE RUN
export CUDA_GRAPH UPDATE_GRAPH UPDATE_BENCH PROFILES PROFILE_ENVS EVAL_BASE EVAL_PHYSICS SWEEP SOLVER_SWEEP
export SCALING_RANKS SCALING_ENVS REPRO_RANKS REPRO_ENVS REPRO_OVERRIDES LATENT_POLICY LATENTS LATENT_TASK
export LATENT_SCENARIO
mkdir -p "$S" "$OUT"
BASE_PYTHONPATH=${PYTHONPATH:-}
export PYTHONPATH="${PYTHONPATH:+$PYTHONPATH:}$PWD/src" PYTHONUNBUFFERED=1
TASK=TacLoco-Go2-WX250s-Tactile-v0

limit() {  # limit MINUTES EXTRA_S: a step's timeout in whole seconds (MINUTES may be fractional)
  awk -v m="$1" -v e="$2" 'BEGIN { printf "%d", m * 60 + e }'
}

step() {  # step NAME TIMEOUT_S COMMAND...
  local name=$1 limit=$2; shift 2
  local start=$SECONDS line rc
  echo "== $(date +%T) $name: $*" >> "$S/log.txt"
  timeout "$limit" "$@" > "$S/$name.stdout" 2>> "$S/log.txt"
  rc=$?
  if [ "$rc" != 0 ]; then  # a failed test prints why on stdout, which does not come back otherwise
    echo "-- $name rc=$rc: the last 60 lines of its stdout" >> "$S/log.txt"
    tail -n 60 "$S/$name.stdout" >> "$S/log.txt"
  fi
  line=$(grep '^{' "$S/$name.stdout" | tail -1 || true)
  echo "{\"step\": \"$name\", \"rc\": $rc, \"wall_s\": $((SECONDS - start)), \"result\": ${line:-null}}" >> "$S/results.jsonl"
  echo "$(date +%T) $name rc=$rc $((SECONDS - start)) s" >> "$S/progress.txt"
  LAST_RC=$rc  # for a plan that decides on a step's outcome
}

before() {  # before NAME TIMEOUT_S SCRIPT ARGS...: a benchmark of the code in .before/
  local name=$1 limit=$2; shift 2
  [ -d .before/src ] && step "$name" "$limit" env PYTHONPATH="${SITE:-/tmp/site}:$PWD/.before/src" python ".before/$@"
}

bench() {  # the benchmarks, before and after, the CUDA-only tests and the physics sweep
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  cubins "before env_4096"  # the difference tells how many modules this machine compiled itself
  step env_4096 420 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 200
  cubins "after env_4096"
  step train_4096 150 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0
  before before_env_4096 240 benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 100
  before before_train_4096 150 benchmarks/train.py --num-envs 4096 --iterations 3 --warmup 1 --device cuda:0
  step profile_4096 90 python benchmarks/physics_profile.py --num-envs 4096 --device cuda:0 --steps 20
  for n in 16384 8192; do
    step "env_$n" 150 python benchmarks/env.py --task $TASK --num-envs $n --device cuda:0 --steps 100
    step "train_$n" 150 python benchmarks/train.py --num-envs $n --iterations 3 --warmup 1 --device cuda:0
  done
  step go2_env_4096 240 python benchmarks/env.py --task TacLoco-Go2-Flat-v0 --num-envs 4096 --device cuda:0 --steps 200
  step go2_train_4096 150 python benchmarks/train.py --task TacLoco-Go2-Flat-v0 --num-envs 4096 --iterations 6 \
    --warmup 2 --device cuda:0
  save_kernel_cache
  step cuda_tests 240 python -m pytest -q -x tests/test_rl_sync_free.py "tests/test_cuda.py::test_cuda_reset_and_randomisation_stay_on_device"
  sweep
}

sweep() {  # the physics sweep: benchmarks/physics.py (with the grasp's drift and hold) per SWEEP option, one process each
  local option
  for option in $SWEEP; do
    step "sweep_$(echo "$option" | tr ':=.' '___')" 150 python benchmarks/physics.py --num-envs 4096 --steps 100 \
      --device cuda:0 --tactile $(sweep_flag "$option")
  done
}

solver_sweep() {  # per SOLVER_SWEEP option: the solver's iteration counts under the shipped tac_loco policy, the
  # replayed env step's speed and, for an option other than default, that policy's EPISODES evaluation under it
  local option tag flag
  for option in $SOLVER_SWEEP; do
    tag=$(echo "$option" | tr ':=.' '___') && flag=$(sweep_flag "$option")
    step "solver_$tag" 200 python benchmarks/solver_iterations.py --num-envs 4096 --device cuda:0 --steps 100 \
      --warmup 50 $flag
    step "solver_env_$tag" 200 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 200 \
      --cuda-graph $flag
    [ "$option" = default ] && continue
    evaluation "solver_eval_$tag" "solver_$tag" tac_loco policies/tac_loco/policy.pt \
      "env.scene.physics.${option#physics:}"
  done
}

sweep_flag() {  # sweep_flag OPTION: physics.py's flag for default, physics:FIELD=V, solver:KEY=V or mjw:KEY=V
  case "$1" in
    default) ;;
    physics:*=*) echo "--physics ${1#physics:}" ;;
    solver:*=*) echo "--solver-option ${1#solver:}" ;;
    mjw:*=*) echo "--mjw-option ${1#mjw:}" ;;
    *) return 2 ;;
  esac
}

graph() {  # the captured CUDA graphs: their tests, then each benchmark eager and replayed
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  local tests_rc train_rc
  step graph_tests 420 python -m pytest -q -x tests/test_cuda_graph.py tests/test_rl_sync_free.py tests/test_rl_tf32.py
  tests_rc=$LAST_RC
  step graph_env_4096 300 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 200 --cuda-graph
  step env_profile_4096 150 python benchmarks/physics_profile.py --env --num-envs 4096 --device cuda:0 --steps 20
  step graph_env_profile_4096 150 python benchmarks/physics_profile.py --env --num-envs 4096 --device cuda:0 \
    --steps 20 --cuda-graph
  step rollout_profile_4096 200 python benchmarks/physics_profile.py --rollout --num-envs 4096 --device cuda:0 --steps 5
  step train_4096 150 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0
  step graph_train_4096 200 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0 \
    --cuda-graph
  train_rc=$LAST_RC
  save_kernel_cache
  step graph_train_16384 200 python benchmarks/train.py --num-envs 16384 --iterations 3 --warmup 2 --device cuda:0 \
    --cuda-graph
  step go2_graph_env_4096 240 python benchmarks/env.py --task TacLoco-Go2-Flat-v0 --num-envs 4096 --device cuda:0 \
    --steps 200 --cuda-graph
  step go2_graph_train_4096 200 python benchmarks/train.py --task TacLoco-Go2-Flat-v0 --num-envs 4096 --iterations 6 \
    --warmup 2 --device cuda:0 --cuda-graph
  if [ "$tests_rc" = 0 ] && [ "$train_rc" = 0 ]; then touch "$S/graph.ok"; fi
  echo "$(date +%T) graph tests rc=$tests_rc, graphed training rc=$train_rc" >> "$S/progress.txt"
}

profiles() {  # the env step's kernels eager / compiled / replayed, the physics alone's, the rollout's: one process each
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  local profile="python benchmarks/physics_profile.py --num-envs $PROFILE_ENVS --device cuda:0 --steps 20"
  local name
  for name in $PROFILES; do
    case "$name" in
      eager) step profile_env_eager 300 $profile --env ;;
      compiled) step profile_env_compiled 420 $profile --env --compile-managers ;;
      graph) step profile_env_graph 300 $profile --env --cuda-graph ;;
      managers) step profile_env_managers 300 $profile --env --graph-managers ;;
      physics) step profile_physics 300 $profile ;;
      env_physics) step profile_env_physics 300 $profile --env --env-physics ;;
      rollout) step profile_rollout 300 $profile --rollout --steps 5 ;;
      conditional) step profile_conditional 120 $profile --conditional-probe 10 ;;
    esac
  done
}

graph_tests() {  # the captured graphs' CUDA tests alone: when they pass, a later repro of the plan replays (auto)
  step graph_tests 420 python -m pytest -q -x tests/test_cuda_graph.py tests/test_rl_graph_update.py
  if [ "$LAST_RC" = 0 ]; then touch "$S/graph.ok" "$S/update.ok"; fi
}

graphed_update() {  # train.cuda_graph_update: its CUDA test, then the training benchmark without and with it
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  local train="python benchmarks/train.py --device cuda:0 --warmup 3 --cuda-graph"
  local tests_rc
  step update_tests 300 python -m pytest -q -x tests/test_rl_graph_update.py
  tests_rc=$LAST_RC
  case " $UPDATE_BENCH " in *" base "*) step update_base_train_4096 240 $train --num-envs 4096 --iterations 6 ;; esac
  step update_train_4096 240 $train --num-envs 4096 --iterations 6 --cuda-graph-update
  if [ "$tests_rc" = 0 ] && [ "$LAST_RC" = 0 ]; then touch "$S/update.ok"; fi
  case " $UPDATE_BENCH " in *" tf32 "*)
    step update_tf32_train_4096 240 $train --num-envs 4096 --iterations 6 --cuda-graph-update --tf32 ;; esac
  case " $UPDATE_BENCH " in *" cap10 "*)
    step update_tf32_cap10_train_4096 240 $train --num-envs 4096 --iterations 6 --cuda-graph-update --tf32 \
      --physics iterations=10 ;; esac
  case " $UPDATE_BENCH " in *" 16384 "*)
    step update_train_16384 300 $train --num-envs 16384 --iterations 3 --cuda-graph-update ;; esac
  case " $UPDATE_BENCH " in *" tf32_16384 "*)
    step update_tf32_train_16384 300 $train --num-envs 16384 --iterations 3 --cuda-graph-update --tf32 ;; esac
}

scaling() {  # PLAN=scaling: torchrun's training throughput on each SCALING_RANKS count of this machine's GPUs
  local gpus ranks
  gpus=$(nvidia-smi -L 2>/dev/null | grep -c '^GPU')
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  for ranks in $SCALING_RANKS; do
    if [ "$ranks" -gt "$gpus" ]; then
      echo "$(date +%T) scaling: $ranks ranks need $ranks GPUs, this machine has $gpus; skipped" >> "$S/progress.txt"
      continue
    fi
    step "scaling_train_$ranks" 300 python -m torch.distributed.run --standalone --nproc_per_node="$ranks" \
      benchmarks/train.py --num-envs "$SCALING_ENVS" --iterations 6 --warmup 2 --device cuda --cuda-graph
  done
}

compiled() {  # env.compile_managers: the env step eager / compiled / compiled and replayed in one process, its tests,
  # then graphed training without and with it (two processes)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >> "$S/log.txt"
  step compile_env_4096 420 python benchmarks/env.py --task $TASK --num-envs 4096 --device cuda:0 --steps 200 \
    --compile-managers --cuda-graph
  step compile_tests 420 python -m pytest -q -x tests/test_compiled_managers.py
  step compile_base_train_4096 200 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 \
    --device cuda:0 --cuda-graph
  step compile_train_4096 420 python benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0 \
    --cuda-graph --compile-managers
  step compile_train_16384 420 python benchmarks/train.py --num-envs 16384 --iterations 3 --warmup 2 \
    --device cuda:0 --cuda-graph --compile-managers
}

graphed_managers() {  # env.graph_managers: its tests, the env step three ways in one process, eager training with it
  # the watchdogs print where a hung step waits (its first GPU try, 2026-12-24, did not finish in 80 s); the CPU
  # tests are left out: on a fresh machine they compile every CPU kernel first, minutes
  local env=(benchmarks/env.py --num-envs 4096 --device cuda:0 --steps 200 --graph-managers --cuda-graph
    --watchdog-s 200)
  local train=(benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0)
  step managers_tests 420 python -m pytest -q -o faulthandler_timeout=150 tests/test_cuda_graph.py -k \
    "matches_the_eager_step"
  step managers_env_4096 300 python "${env[@]}" --task $TASK
  step managers_go2_env_4096 240 python "${env[@]}" --task TacLoco-Go2-Flat-v0
  step managers_base_train_4096 240 python "${train[@]}"
  step managers_train_4096 240 python "${train[@]}" --graph-managers
}

graph_override() {  # repro's train.cuda_graph; auto: true once graph tests passed on this machine (graph.ok)
  case "$CUDA_GRAPH" in
    true) echo "train.cuda_graph=true" ;;
    false) echo "train.cuda_graph=false" ;;
    auto) if [ -f "$S/graph.ok" ]; then echo "train.cuda_graph=true"; else echo "train.cuda_graph=false"; fi ;;
    *) echo "CUDA_GRAPH=$CUDA_GRAPH: allowed auto, true, false" >&2; return 2 ;;
  esac
}

update_override() {  # repro's train.cuda_graph_update; auto: true once update tests passed here (update.ok)
  case "$UPDATE_GRAPH" in
    true) echo "train.cuda_graph_update=true" ;;
    false) echo "train.cuda_graph_update=false" ;;
    auto) if [ -f "$S/update.ok" ]; then echo "train.cuda_graph_update=true"
          else echo "train.cuda_graph_update=false"; fi ;;
    *) echo "UPDATE_GRAPH=$UPDATE_GRAPH: allowed auto, true, false" >&2; return 2 ;;
  esac
}

short_runs() {  # the soak beside short training runs of both tasks
  # the soak shares the GPU with the training runs: its wall time is no benchmark, and the GPU has room for both
  step soak_4096 $(limit "$SOAK_MIN" 180) python benchmarks/soak.py --num-envs 4096 --env-steps 100000000 \
    --device cuda:0 --max-minutes "$SOAK_MIN" &
  local soak=$!
  step train_tac_loco $(limit "$TRAIN_MIN" 240) python train.py task=tac_loco train.log_dir="$S/logs" \
    train.run_name="$RUN" train.max_minutes="$TRAIN_MIN" train.save_interval=25
  step train_go2_flat $(limit "$GO2_MIN" 180) python train.py task=go2_flat train.log_dir="$S/logs" \
    train.run_name="$RUN" train.max_minutes="$GO2_MIN"
  wait "$soak"
}

share() {  # SHARE_K trainings at once on the one GPU (each 4096 envs, captured rollouts): is sharing it worth more
  # than one run at a time? Each process times 20 iterations after its build; the timed spans overlap when the
  # builds take about as long. The sum of a group's env_steps_per_s against the one-process line answers it.
  local k i
  for k in ${SHARE_K:-1 2 3}; do
    for i in $(seq "$k"); do
      step "share_${k}_$i" 420 python benchmarks/train.py --num-envs 4096 --iterations 20 --warmup 2 --device cuda:0 \
        --cuda-graph &
    done
    wait
  done
  python - "$S/results.jsonl" > "$S/share_gain.txt" <<'PY'
import json, sys
rates = {}
for line in open(sys.argv[1]):
    row = json.loads(line)
    if row["step"].startswith("share_") and row["rc"] == 0 and row["result"]:
        k = int(row["step"].split("_")[1])
        rates.setdefault(k, []).append(row["result"]["env_steps_per_s"])
solo = rates.get(1, [0.0])[0]
gains = {k: sum(v) / solo for k, v in rates.items() if solo > 0 and len(v) == k}
print(max(gains.get(2, 0.0), gains.get(3, 0.0)))
PY
  echo "$(date +%T) sharing the GPU: $(cat "$S/share_gain.txt") x one run's env steps (best of 2 and 3 at once)" >> "$S/progress.txt"
}

parallel_repro() {  # REPRO_PARALLEL: 1 or 0, or auto: at once when PLAN=share ran earlier and gained 15 % or more
  case "${REPRO_PARALLEL:-0}" in
    1) return 0 ;;
    auto) awk '{ exit !($1 >= 1.15) }' "$S/share_gain.txt" 2>/dev/null ;;
    *) return 1 ;;
  esac
}

soak() {  # the issue's 100 M env-steps of random actions with pulls at 4096 envs, alone on the GPU (SOAK_MIN caps it)
  step soak_4096 $(limit "$SOAK_MIN" 180) python benchmarks/soak.py --num-envs 4096 --env-steps 100000000 \
    --device cuda:0 --max-minutes "$SOAK_MIN"
}

repro() {  # a resumed run's train.max_iterations counts the iterations still to do, up to the schedule's total
  # REPRO_PARALLEL=1 trains all TASKS at once on the one GPU, auto does when an earlier PLAN=share gained >= 15 %
  local task latest resume total left graph_flag update_flag launcher envs overrides
  read -r -a overrides <<< "$REPRO_OVERRIDES"  # Hydra words, each without spaces
  graph_flag=$(graph_override) || return 2
  update_flag=$(update_override) || return 2
  launcher=(python) envs=()
  if [ "$REPRO_RANKS" -gt 1 ]; then
    launcher=(python -m torch.distributed.run --standalone --nproc_per_node="$REPRO_RANKS")
    update_flag=train.cuda_graph_update=false
  fi
  [ -n "$REPRO_ENVS" ] && envs=(env.num_envs="$REPRO_ENVS")
  total=$(schedule_total)
  for task in $TASKS; do
    resume=() left=$total
    latest=$(newest_checkpoint "runs/$task/$RUN")
    if [ -z "$latest" ] && ls "runs/$task/$RUN"/events.out.tfevents.* > /dev/null 2>&1; then
      # a finished run's final checkpoint leaves the tree (git history keeps it); a lost one must not restart at 0
      echo "$(date +%T) $task/$RUN: runs/$task/$RUN has event files but no checkpoint; not training it again" >> "$S/progress.txt"
      continue
    fi
    [ -n "$latest" ] && left=$((total - $(echo "$latest" | tr -dc 0-9) - 1))
    if [ "$left" -le 0 ]; then echo "$(date +%T) $task/$RUN: all $total iterations done" >> "$S/progress.txt"; continue; fi
    if [ -n "$latest" ]; then
      mkdir -p "$S/logs/$task/$RUN" && cp "runs/$task/$RUN/$latest" "$S/logs/$task/$RUN/"
      resume=(train.resume="$S/logs/$task/$RUN/$latest" train.fresh_envs=true)
    fi
    step "train_$task" $(limit "$REPRO_MIN" 240) "${launcher[@]}" train.py task="$task" schedule=short \
      seed="${SEED:-0}" train.log_dir="$S/logs" train.run_name="$RUN" train.max_minutes="$REPRO_MIN" \
      train.save_interval=50 train.max_iterations="$left" "$graph_flag" "$update_flag" "${envs[@]}" "${resume[@]}" \
      "${overrides[@]}" &
    parallel_repro || wait
  done
  wait
}

schedule_total() {  # the iterations a run trains to: REPRO_TOTAL, else those of schedule=short
  [ -n "$REPRO_TOTAL" ] && { echo "$REPRO_TOTAL"; return; }
  python -c "from omegaconf import OmegaConf; print(OmegaConf.load('tasks/schedule/short.yaml').train.max_iterations)"
}

evaluations() {  # each task's exported policy of runs/<task>/<RUN>/, the paper's protocol and the unseen scenarios
  local task policy scenario scenarios name last
  last=$(($(schedule_total) - 1))
  for task in $TASKS; do
    if [ -d "$S/logs/$task/$RUN" ] && [ ! -f "$S/logs/$task/$RUN/model_$last.pt" ] && [ "${EVAL_UNFINISHED:-0}" != 1 ]; then
      echo "$(date +%T) $task/$RUN: trained in this plan but not to iteration $last; not evaluated (EVAL_UNFINISHED=1 does)" >> "$S/progress.txt"
      continue
    fi
    policy="$S/logs/$task/$RUN/exported/policy.pt"  # trained by a repro earlier in this plan, else the repository's
    [ -f "$policy" ] || policy="runs/$task/$RUN/exported/policy.pt"
    [ -f "$policy" ] || policy="policies/$task/policy.pt"  # a finished run's export, shipped (policies/README.md)
    if [ ! -f "$policy" ]; then
      echo "$(date +%T) $task/$RUN: no exported policy to evaluate (looked in $S/logs, runs/$task/$RUN, policies/$task)" >> "$S/progress.txt"
      continue
    fi
    echo "$(date +%T) $task/$RUN: evaluating $policy" >> "$S/progress.txt"
    scenarios="$([ "$EVAL_BASE" = 1 ] && echo base) $(case " $GENERALISE " in *" $task "*) echo "$SCENARIOS" ;; esac)"
    for scenario in $scenarios; do
      name="eval_${task}_$scenario"
      evaluation "$name" "$name" "$task" "$policy" $(scenario_overrides "$scenario") $(physics_overrides)
    done
  done
}

latent_pair() {  # LATENT_POLICY through each LATENTS encoder in LATENT_SCENARIO, the paper's protocol
  local task=$LATENT_TASK latent name suffix=""
  [ "$LATENT_SCENARIO" = base ] || suffix="_$LATENT_SCENARIO"
  echo "$(date +%T) $task: evaluating $LATENT_POLICY through the $LATENTS latents ($LATENT_SCENARIO)" >> "$S/progress.txt"
  for latent in $LATENTS; do
    name="eval_${task}_latent_$latent$suffix"
    evaluation "$name" "$name" "$task" "$LATENT_POLICY" eval.latent="$latent" \
      $(scenario_overrides "$LATENT_SCENARIO") $(physics_overrides)
  done
}

evaluation() {  # evaluation STEP FOLDER TASK POLICY [OVERRIDE...]: EPISODES rollouts, summary and plots in $S/eval/FOLDER
  local name=$1 folder=$S/eval/$2 task=$3 policy=$4
  shift 4
  mkdir -p "$folder"
  step "$name" $(limit "$EVAL_MIN" 60) python evaluate.py task="$task" eval.policy="$policy" \
    eval.episodes="$EPISODES" eval.out="$folder/summary.json" eval.plots_dir="$folder" "$@"
}

physics_overrides() {  # EVAL_PHYSICS's FIELD=VALUE words as the evaluation's env.scene.physics overrides
  local assignment
  for assignment in $EVAL_PHYSICS; do echo "env.scene.physics.$assignment"; done
}

scenario_overrides() {  # base: the training object; sphere, strawberry, ...: an unseen object; push: extra 5.6 N pushes
  case "$1" in
    base) ;;
    push) echo "eval.disturbance_n=5.6" ;;
    *) echo "eval.object=$1" ;;
  esac
}

KERNEL_CACHE=${WARP_CACHE_PATH:-$HOME/.cache/warp}

cubins() {  # cubins WHEN: the count of compiled CUDA modules in the kernel cache, in progress.txt
  echo "$(date +%T) $(find "$KERNEL_CACHE" -name '*.cubin' 2>/dev/null | wc -l) cubins in the kernel cache $1" >> "$S/progress.txt"
}

save_kernel_cache() {  # the compiled kernels, for later leases: a fresh machine spends ~3 minutes compiling them
  tar -czf "$S/kernel_cache.tgz.tmp" -C "$KERNEL_CACHE" . && mv "$S/kernel_cache.tgz.tmp" "$S/kernel_cache.tgz"
  echo "$(date +%T) kernel cache $(du -sh "$KERNEL_CACHE" | cut -f1) -> $(du -h "$S/kernel_cache.tgz" | cut -f1)" >> "$S/progress.txt"
}

restore_kernel_cache() {  # $KC_PARTS/kernel_cache.tgz.part.* carried from an earlier lease's collect
  # KC_PARTS (default .kernel_cache, carried with the start call) may name a folder on the device that earlier calls
  # filled one part at a time, for when the tree and the whole cache together pass what one call sends (64 MiB)
  local parts=${KC_PARTS:-.kernel_cache}
  ls "$parts"/kernel_cache.tgz.part.* > /dev/null 2>&1 || return 0
  mkdir -p "$KERNEL_CACHE" && cat "$parts"/kernel_cache.tgz.part.* | tar -xz -C "$KERNEL_CACHE" \
    && echo "kernel cache restored: $(du -sh "$KERNEL_CACHE" | cut -f1)"
}

in_parts() {  # a file comes back only under 16 MiB: larger ones in 15 MiB parts (cat them back together in order)
  if [ "$(stat -c %s "$1")" -gt $((15 * 1024 * 1024)) ]; then split -b 15M "$1" "$1.part." && rm "$1"; fi
}

OUT_FILES=8 OUT_BYTES=$((60 * 1024 * 1024))  # what one call brings back (the tool: 8 files, 16 MiB each, 64 MiB)

offer() {  # offer FILE...: move one item (a file or all its parts) into the staged $OUT if the whole of it fits
  if [ $(($(find "$STAGE" -type f | wc -l) + $#)) -le $OUT_FILES ] \
    && [ "$(du -cb "$STAGE" "$@" | tail -1 | cut -f1)" -le $OUT_BYTES ]; then
    mv "$@" "$STAGE"/ && return 0
  fi
  echo "$(date +%T) held back for a later call (8 files, 60 MiB a call): $(basename -a "$@" | tr '\n' ' ')" \
    >> "$S/progress.txt"
  rm -f "$@"
  return 1
}

runs_newest_first() {  # this RUN's run directories, the one with the most recently written file first
  local run_dir
  for run_dir in "$S"/logs/*/"$RUN"; do
    [ -d "$run_dir" ] && echo "$(find "$run_dir" -type f -printf '%T@\n' | sort -n | tail -1) $run_dir"
  done | sort -rn | cut -d' ' -f2
}

collect() {  # $OUT within the limits, in this order: results and log, evaluations, the training runs newest first
  # (each its <task>.tar of stdout, events, export and config, and its latest checkpoint without env state), then the
  # Warp kernel cache; an item that does not fit stays for a later call
  local work=$S/collect STAGE=$S/collect/out run_dir task latest slim call
  rm -rf "$work" && mkdir -p "$STAGE" "$work/items"
  cp "$S/results.jsonl" "$S/log.txt" "$STAGE/" 2>/dev/null
  if [ -d "$S/eval" ]; then
    tar -cf "$work/items/eval.tar" -C "$S/eval" . && in_parts "$work/items/eval.tar"
    offer "$work"/items/eval.tar*
  fi
  cat "$S/progress.txt" 2>/dev/null
  for run_dir in $(runs_newest_first); do
    task=$(basename "$(dirname "$run_dir")")
    [ -f "$S/train_$task.stdout" ] && cp "$S/train_$task.stdout" "$run_dir/train_stdout.log"
    tar -cf "$work/items/$task.tar" -C "$run_dir" --exclude='model_*.pt' . && in_parts "$work/items/$task.tar"
    offer "$work/items/$task.tar"* || continue
    latest=$(newest_checkpoint "$run_dir")
    [ -n "$latest" ] || continue
    slim="$work/items/${task}_$latest"
    python -m tac_loco.rl.slim "$run_dir/$latest" "$slim" && in_parts "$slim" && offer "$slim"*
  done
  call=$(cat "$S/call" 2>/dev/null)
  if [ -f "$S/kernel_cache.tgz" ] && [ "$(cat "$S/kernel_cache.sent" 2>/dev/null || echo "$call")" = "$call" ] \
    && [ "$(stat -c %s "$S/kernel_cache.tgz")" -le $((45 * 1024 * 1024)) ]; then  # once, to every collect of one call
    split -b 15M "$S/kernel_cache.tgz" "$work/items/kernel_cache.tgz.part." \
      && offer "$work"/items/kernel_cache.tgz.part.* && echo "$call" > "$S/kernel_cache.sent"
  fi
  find "$OUT" -mindepth 1 -delete 2>/dev/null
  mv "$STAGE"/* "$OUT"/ 2>/dev/null
  ls -la "$OUT"
}

wait_for() {  # wait_for SECONDS: until the plan is done or SECONDS pass, collecting every 120 s so that a call cut off
  local until=$((SECONDS + $1)) next=$((SECONDS + 120))  # by its limit still brings back what was done
  while [ ! -f "$S/plan.done" ] && [ $SECONDS -lt $until ]; do
    sleep 5
    if [ $SECONDS -ge $next ]; then collect > /dev/null 2>&1; next=$((SECONDS + 120)); fi
  done
  [ -f "$S/plan.done" ] && echo "plan done"
}

read_text() {  # read_text FILE: its text, a .gz decompressed
  case $1 in *.gz) gzip -dc "$1" ;; *) cat "$1" ;; esac
}

drop_superseded() {  # drop_superseded NEW OLD...: remove each OLD whose non-empty text begins NEW's text
  # A collect brings back the whole console log, plan log and results of a step so far, so an earlier collect of the
  # same step is a prefix of the later one: only the later one is kept. Another step's files differ from the start.
  local new=$1 old size
  shift
  for old in "$@"; do
    [ -f "$old" ] && [ "$old" != "$new" ] || continue
    size=$(read_text "$old" | wc -c)
    if [ "$size" -gt 0 ] && cmp -s <(read_text "$old") <(read_text "$new" | head -c "$size"); then
      rm -f "$old" && echo "$old: an earlier collect of $(basename "$new"), dropped"
    fi
  done
  return 0
}

unpack() {  # unpack FILES_AT (here, after a call): runs into runs/<task>/<RUN>/, the kernel cache, results, evaluations
  local from=$1 tar task run_dir tmp stamp ckpt
  stamp=$(date +%Y%m%d_%H%M%S)
  for tar in "$from"/*.tar "$from"/*.tar.part.aa; do  # a run's tar over 15 MiB comes in parts
    [ -f "$tar" ] || continue
    tar=${tar%.part.aa}
    task=$(basename "$tar" .tar)
    [ "$task" = eval ] && continue
    run_dir="runs/$task/$RUN" tmp=$(mktemp -d)
    mkdir -p "$run_dir" && { if [ -f "$tar" ]; then cat "$tar"; else cat "$tar".part.*; fi; } | tar -x -C "$tmp"
    # one per call, gzipped: the console log of a long run is megabytes of text, and every tracked byte travels
    [ -f "$tmp/train_stdout.log" ] && mv "$tmp/train_stdout.log" "$tmp/train_stdout_$stamp.log" \
      && gzip -9 "$tmp/train_stdout_$stamp.log"
    cp -r "$tmp"/. "$run_dir"/ && rm -rf "$tmp"
    [ -f "$run_dir/train_stdout_$stamp.log.gz" ] \
      && drop_superseded "$run_dir/train_stdout_$stamp.log.gz" "$run_dir"/train_stdout_*.log.gz
    ckpt=$(ls "$from" | grep -E "^${task}_model_[0-9]+\.pt(\.part\.aa)?$" | head -1)
    if [ -n "$ckpt" ]; then  # the run's one checkpoint, replaced only by one that loads (a part may be missing)
      ckpt=${ckpt%.part.aa}
      cat "$from/$ckpt"* > "$tmp.pt"
      if python -c "import sys, torch; torch.load(sys.argv[1], map_location='cpu', weights_only=False)" "$tmp.pt" 2> /dev/null; then
        rm -f "$run_dir"/model_*.pt && mv "$tmp.pt" "$run_dir/${ckpt#"${task}_"}"
      else
        echo "$run_dir: $ckpt is incomplete (a part did not come back); the run's checkpoint is unchanged" >&2
        rm -f "$tmp.pt"
      fi
    fi
    echo "$run_dir: $(ls "$run_dir" | tr '\n' ' ')"
  done
  if ls "$from"/kernel_cache.tgz.part.* > /dev/null 2>&1; then
    mkdir -p .kernel_cache && rm -f .kernel_cache/kernel_cache.tgz.part.* && cp "$from"/kernel_cache.tgz.part.* .kernel_cache/
  fi
  if ls "$from"/eval.tar* > /dev/null 2>&1; then
    mkdir -p "results/$RUN" && cat "$from"/eval.tar* | tar -x -C "results/$RUN" && echo "results/$RUN: evaluations"
    # each 8000-rollout summary is 1.6 MB of per-episode lists, a third of that gzipped (compare reads .json.gz)
    find "results/$RUN" -name summary.json -exec gzip -9 -f {} +
  fi
  mkdir -p benchmarks/results
  if [ -f "$from/results.jsonl" ]; then
    cp "$from/results.jsonl" "benchmarks/results/${RUN}_$stamp.jsonl"
    drop_superseded "benchmarks/results/${RUN}_$stamp.jsonl" benchmarks/results/"${RUN}"_*.jsonl
  fi
  if [ -f "$from/log.txt" ]; then
    cp "$from/log.txt" "benchmarks/results/${RUN}_$stamp.log"
    drop_superseded "benchmarks/results/${RUN}_$stamp.log" benchmarks/results/"${RUN}"_*.log
  fi
  return 0
}

PLANS="plan bench graph graphtests profile update compile managers repro eval latent soak share sweep solver scaling"

check_plans() {  # every word of PLAN names a plan, or the start fails at once naming the bad one
  local name
  [ -n "${PLAN:-plan}" ] || { echo "PLAN is empty; allowed: $PLANS (several run in order: PLAN=\"bench repro\")" >&2; return 2; }
  for name in ${PLAN:-plan}; do
    case " $PLANS " in
      *" $name "*) ;;
      *) echo "PLAN: unknown plan '$name'; allowed: $PLANS (several run in order: PLAN=\"bench repro\")" >&2; return 2 ;;
    esac
  done
  check_words PROFILES "$PROFILES" "eager compiled graph managers physics env_physics rollout conditional" \
    && check_words UPDATE_BENCH "$UPDATE_BENCH" "base tf32 16384 tf32_16384 cap10" && check_words EVAL_BASE "$EVAL_BASE" "0 1" \
    && check_profile_envs && check_repro_total && check_sweep && check_solver_sweep && check_eval_physics && check_scaling && check_latent && graph_override > /dev/null && update_override > /dev/null
}

check_profile_envs() {  # PROFILE_ENVS is an env count
  [[ "$PROFILE_ENVS" =~ ^[1-9][0-9]*$ ]] && return 0
  echo "PROFILE_ENVS=$PROFILE_ENVS: allowed a positive env count" >&2
  return 2
}

check_repro_total() {  # REPRO_TOTAL is empty (the schedule's) or an iteration count
  [ -z "$REPRO_TOTAL" ] || [[ "$REPRO_TOTAL" =~ ^[1-9][0-9]*$ ]] && return 0
  echo "REPRO_TOTAL=$REPRO_TOTAL: allowed empty (schedule=short's 2000) or a positive iteration count" >&2
  return 2
}

check_sweep() {  # each SWEEP option names its kind, or the start fails naming it
  local option
  for option in $SWEEP; do
    sweep_flag "$option" > /dev/null \
      || { echo "SWEEP: bad option '$option'; allowed: default, physics:FIELD=VALUE, solver:KEY=VALUE, mjw:KEY=VALUE" >&2
           return 2; }
  done
}

check_solver_sweep() {  # each SOLVER_SWEEP option is default or physics:FIELD=VALUE (the env's scene takes no other)
  local option
  for option in $SOLVER_SWEEP; do
    case "$option" in
      default | physics:*=*) ;;
      *) echo "SOLVER_SWEEP: bad option '$option'; allowed: default, physics:FIELD=VALUE" >&2; return 2 ;;
    esac
  done
}

check_count() {  # check_count NAME VALUE WHAT: VALUE is a whole number >= 1, or fail naming NAME and WHAT
  case "$2" in
    '' | *[!0-9]* | 0*) echo "$1: bad $3 '$2'; allowed: a whole number >= 1" >&2; return 2 ;;
  esac
}

check_scaling() {  # the rank and env counts of PLAN=scaling and of a repro on several ranks (REPRO_ENVS may be empty)
  local ranks
  for ranks in $SCALING_RANKS; do check_count SCALING_RANKS "$ranks" "rank count" || return 2; done
  check_count SCALING_ENVS "$SCALING_ENVS" "env count" && check_count REPRO_RANKS "$REPRO_RANKS" "rank count" \
    && { [ -z "$REPRO_ENVS" ] || check_count REPRO_ENVS "$REPRO_ENVS" "env count"; }
}

check_latent() {  # PLAN=latent: its encoders known, its checkpoint in the tree, one task to build it in
  case " ${PLAN:-plan} " in *" latent "*) ;; *) return 0 ;; esac
  check_words LATENTS "$LATENTS" "history privileged" || return 2
  local scenarios="base sphere strawberry push"  # scenario_overrides' words
  check_words LATENT_SCENARIO "$LATENT_SCENARIO" "$scenarios" || return 2
  [ "$(wc -w <<< "$LATENT_SCENARIO")" = 1 ] \
    || { echo "LATENT_SCENARIO='$LATENT_SCENARIO': one scenario a plan; allowed: ${scenarios// /, }" >&2; return 2; }
  if [ -z "$LATENT_POLICY" ] || [ ! -f "$LATENT_POLICY" ]; then
    echo "LATENT_POLICY='$LATENT_POLICY': no such checkpoint in the tree; PLAN=latent needs a training checkpoint," \
      "e.g. LATENT_POLICY=latent_model_2599.pt after git show <commit>:runs/tac_loco/<run>/model_2599.pt > it" >&2
    return 2
  fi
  [ "$(wc -w <<< "$LATENT_TASK")" = 1 ] && return 0
  echo "LATENT_TASK='$LATENT_TASK': PLAN=latent evaluates one checkpoint, so one task; allowed: one task name," \
    "e.g. LATENT_TASK=tac_loco" >&2
  return 2
}

check_eval_physics() {  # each EVAL_PHYSICS word is FIELD=VALUE (evaluate.py names a field PhysicsCfg lacks)
  local assignment
  for assignment in $EVAL_PHYSICS; do
    case "$assignment" in
      [a-z]*=?*) ;;
      *) echo "EVAL_PHYSICS: bad assignment '$assignment'; allowed: FIELD=VALUE of PhysicsCfg, e.g. iterations=10" >&2
         return 2 ;;
    esac
  done
}

check_words() {  # check_words NAME "VALUE" "ALLOWED": each word of VALUE is one of ALLOWED, or fail naming it
  local word
  for word in $2; do
    case " $3 " in
      *" $word "*) ;;
      *) echo "$1: unknown word '$word'; allowed: $3" >&2; return 2 ;;
    esac
  done
}

run_plans() {  # PLAN's plans in order (plan = bench, then the soak and short runs), then the mark wait_for looks for
  local name
  for name in ${PLAN:-plan}; do
    case "$name" in
      plan) bench; short_runs ;;
      bench) bench ;;
      graph) graph ;;
      graphtests) graph_tests ;;
      profile) profiles ;;
      update) graphed_update ;;
      compile) compiled ;;
      managers) graphed_managers ;;
      repro) repro ;;
      eval) evaluations ;;
      latent) latent_pair ;;
      soak) soak ;;
      share) share ;;
      sweep) sweep ;;
      solver) solver_sweep ;;
      scaling) scaling ;;
    esac
  done
  touch "$S/plan.done"
}

newest_checkpoint() {  # newest_checkpoint DIR: the model_<it>.pt of DIR with the highest iteration, or nothing
  ls "$1" 2>/dev/null | grep -E '^model_[0-9]+\.pt$' | sort -t_ -k2 -n | tail -1
}

carry_checkpoints() {  # carry_checkpoints TO: an earlier plan's newest checkpoint of each run of this RUN, where it is
  # ahead of the tree's runs/<task>/<RUN>/, into TO/<task>/ (a later start on the same machine continues from it)
  local run_dir task theirs ours
  for run_dir in "$S"/logs/*/"$RUN"; do
    [ -d "$run_dir" ] || continue
    task=$(basename "$(dirname "$run_dir")") theirs=$(newest_checkpoint "$run_dir") ours=$(newest_checkpoint "runs/$task/$RUN")
    [ -n "$theirs" ] || continue
    if [ -z "$ours" ] || [ "$(echo "$theirs" | tr -dc 0-9)" -gt "$(echo "$ours" | tr -dc 0-9)" ]; then
      mkdir -p "$1/$task" && cp "$run_dir/$theirs" "$1/$task/"
      echo "$(date +%T) $task/$RUN: continuing from the earlier plan's $theirs (the tree has ${ours:-none})" >&2
    fi
  done
}

carry_graph_markers() {  # an earlier plan's passed graph tests (graph.ok, update.ok) hold for the later plans of the
  # same machine: CUDA_GRAPH=auto and UPDATE_GRAPH=auto keep replaying without the tests run again in each plan
  local marker
  for marker in graph.ok update.ok; do
    [ -f "$S/$marker" ] || continue
    cp "$S/$marker" "$1/" && echo "$(date +%T) $marker: the graph tests passed in an earlier plan on this machine" >&2
  done
}

plan_run() {  # RUN, where the caller gave none, is the one the plan in $S started with (a collect takes its runs)
  [ -z "$RUN_GIVEN" ] && [ -f "$S/run" ] && RUN=$(cat "$S/run")
  return 0
}

case "${1:-}" in
  run) echo "$$" > "$S/plan.pid"; run_plans ;;  # its own pid: the start's processes may end with the device call
  start)  # the plan runs on a copy of the tree: a later call re-sends the working tree, maybe changed
    check_plans || exit 2
    if [ -f "$S/plan.pid" ] && [ ! -f "$S/plan.done" ] && kill -0 "$(cat "$S/plan.pid")" 2> /dev/null; then
      echo "a plan is still running in $S: wait for it (gpu_suite.sh wait) or stop it (gpu_suite.sh stop) first" >&2
      exit 2
    fi
    carried=$(mktemp -d) && carry_checkpoints "$carried" && carry_graph_markers "$carried"
    rm -rf "$S" && mkdir -p "$S/repo" && echo "$$" > "$S/call" && echo "$RUN" > "$S/run"
    mv "$carried"/*.ok "$S"/ 2> /dev/null
    restore_kernel_cache
    tar -c --exclude='./.whl_*' --exclude=./.git . | tar -x -C "$S/repo"
    for task_dir in "$carried"/*/; do
      [ -d "$task_dir" ] && mkdir -p "$S/repo/runs/$(basename "$task_dir")/$RUN" \
        && mv "$task_dir"*.pt "$S/repo/runs/$(basename "$task_dir")/$RUN/"
    done
    rm -rf "$carried"
    (cd "$S/repo" && PYTHONPATH="$BASE_PYTHONPATH" setsid nohup \
      bash benchmarks/gpu_suite.sh run > "$S/plan.out" 2>&1 < /dev/null &)
    for _ in $(seq 100); do [ -s "$S/plan.pid" ] && break; sleep 0.1; done  # the plan writes it first thing
    wait_for "${2:-500}"; collect ;;
  wait) plan_run; echo "$$" > "$S/call"; wait_for "${2:-500}"; collect ;;
  stop)
    plan_run; echo "$$" > "$S/call"
    # the python process itself (not the timeout wrapping it, which would add a SIGTERM: a second signal aborts), and
    # only this folder's: plans side by side in other folders train on
    trainer="^python train.py .*train.log_dir=$S/logs( |$)"
    pkill -INT -f "$trainer" && for _ in $(seq 60); do pgrep -f "$trainer" >/dev/null || break; sleep 2; done
    collect ;;
  unpack) [ -d "${2:-}" ] || { echo "usage: RUN=<run> bash benchmarks/gpu_suite.sh unpack FILES_AT" >&2; exit 2; }
    unpack "$2" ;;
  *) echo "usage: bash benchmarks/gpu_suite.sh start|wait [SECONDS] | stop | unpack FILES_AT" >&2; exit 2 ;;
esac
