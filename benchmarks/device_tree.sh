#!/usr/bin/env bash
# What a device call sends: the working tree, at most 64 MiB with its carried folders (a wheel folder is 26 MB).
# The repository's finished runs, evaluations, shipped policies and figures pass that alone, and no GPU plan reads
# them except the run it continues, so for the calls of a lease the checkout leaves them out (a sparse checkout:
# the files stay in git and come back with `widen`).
#
#   bash benchmarks/device_tree.sh narrow [KEEP...]   # leave out runs/ results/ policies/ docs/images/ but KEEP
#   bash benchmarks/device_tree.sh widen              # the whole checkout again (before unpacking and committing)
#   bash benchmarks/device_tree.sh size               # the bytes a call would send, carried folders aside
#   bash benchmarks/device_tree.sh kit [KEEP...]      # on a fresh checkout: narrow, then the wheel folders and the
#                                                     # CUDA kernel cache a lease carries (about 4 minutes on 2 cores)
#
# KEEP names what the plan reads, e.g. runs/tac_loco_no_force_reward/short_s0 for a repro that continues it, or
# policies/tac_loco for an evaluation of the shipped policy (the folder: policy.pt is read with its policy.json,
# so a KEEP of one file under policies/ is refused). narrow refuses to start while those folders hold
# uncommitted changes, which a sparse checkout could drop.
set -euo pipefail
LEFT_OUT=(runs results policies docs/images)

size() {  # tracked files present on disk and untracked files git does not ignore (what the device tool sends)
  # stat skips the tracked files a narrowed checkout left out (and fails on them: hence the || true)
  { git ls-files -z --cached --others --exclude-standard | xargs -0 -r stat -c %s 2>/dev/null || true; } \
    | awk '{ total += $1 } END { printf "%.1f MB would travel (64 MiB a call, carried folders aside)\n", total / 1e6 }'
}

narrow() {
  local path patterns=('/*')
  if [ -n "$(git status --porcelain -- "${LEFT_OUT[@]}")" ]; then
    echo "device_tree: uncommitted changes under ${LEFT_OUT[*]}; commit them before narrowing:" >&2
    git status --short -- "${LEFT_OUT[@]}" >&2
    return 2
  fi
  for path in "${LEFT_OUT[@]}"; do patterns+=("!/$path/"); done
  for path in "$@"; do
    path=${path%/}
    case "$path" in
      policies/*/*)  # evaluate.py loads policy.pt with the spec beside it; a lone file fails the plan's evaluations
        echo "device_tree: KEEP '$path' is one file of a shipped policy; allowed: its folder, $(dirname "$path")" >&2
        return 2 ;;
    esac
    if [ -z "$(git ls-files -- "$path" | head -1)" ]; then
      echo "device_tree: KEEP '$path' holds no tracked file; allowed: a tracked folder or file, e.g. runs/<task>/<run>" >&2
      return 2
    fi
    patterns+=("/$path/" "/$path")
  done
  git sparse-checkout set --no-cone "${patterns[@]}"
  size
}

kit() {  # a fresh checkout's lease kit: the wheel folders (.whl_1 ..) and the CUDA kernel cache (.kernel_cache/)
  local prepare=${PREPARE_WHEELS:-../shared/device/prepare_wheels.sh} patched
  if [ ! -f "$prepare" ]; then
    echo "device_tree: no $prepare; set PREPARE_WHEELS to the device kit's prepare_wheels.sh" >&2
    return 2
  fi
  narrow "$@"
  # prepare_wheels.sh counts the tree's bytes with `xargs stat` under pipefail, which fails on the files a sparse
  # checkout leaves out (exit 123); its copy here lets those count as absent
  patched=$(mktemp --suffix=.sh)
  sed -e 's/xargs -0 -r stat -c %s 2>\/dev\/null | awk/{ xargs -0 -r stat -c %s 2>\/dev\/null || true; } | awk/' \
    -e "s|^here=.*|here=$(cd "$(dirname "$prepare")" && pwd)|" "$prepare" > "$patched"
  if ! grep -q 'stat -c %s 2>/dev/null || true; }' "$patched"; then
    echo "device_tree: $prepare no longer has the size count this patch expects; run it by hand" >&2
    rm -f "$patched"; return 2
  fi
  bash "$patched" --max-mib 26 gymnasium==1.4.0 farama-notifications==0.0.6 hydra-core==1.3.8 omegaconf==2.3.0 \
    antlr4-python3-runtime==4.9.3 || { rm -f "$patched"; return 2; }
  rm -f "$patched"
  grep -qxF '/.kernel_cache/' .git/info/exclude || echo '/.kernel_cache/' >> .git/info/exclude
  if [ ! -f .kernel_cache/kernel_cache.tgz.part.aa ]; then
    python benchmarks/precompile_cuda.py --task TacLoco-Go2-WX250s-Tactile-v0 --task TacLoco-Go2-Flat-v0 \
      --cache-dir /tmp/warp_sm90 --pack .kernel_cache/kernel_cache.tgz
  fi
  size
}

case "${1:-}" in
  narrow) shift; narrow "$@" ;;
  widen) git sparse-checkout disable && size ;;
  size) size ;;
  kit) shift; kit "$@" ;;
  *) echo "usage: bash benchmarks/device_tree.sh narrow [KEEP...] | widen | size | kit [KEEP...]" >&2; exit 2 ;;
esac
