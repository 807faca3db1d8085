#!/usr/bin/env bash
# What a device call sends: the working tree, at most 64 MiB with its carried folders (a wheel folder is 26 MB).
# The repository's finished runs, evaluations, shipped policies and figures pass that alone, and no GPU plan reads
# them except the run it continues, so for the calls of a lease the checkout leaves them out (a sparse checkout:
# the files stay in git and come back with `widen`).
#
#   bash benchmarks/device_tree.sh narrow [KEEP...]   # leave out runs/ results/ policies/ docs/images/ but KEEP
#   bash benchmarks/device_tree.sh widen              # the whole checkout again (before unpacking and committing)
#   bash benchmarks/device_tree.sh size               # the bytes a call would send, carried folders aside
#
# KEEP names what the plan reads, e.g. runs/tac_loco_no_force_reward/short_s0 for a repro that continues it, or
# policies/tac_loco for an evaluation of the shipped policy. narrow refuses to start while those folders hold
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
    if [ -z "$(git ls-files -- "$path" | head -1)" ]; then
      echo "device_tree: KEEP '$path' holds no tracked file; allowed: a tracked folder or file, e.g. runs/<task>/<run>" >&2
      return 2
    fi
    patterns+=("/$path/" "/$path")
  done
  git sparse-checkout set --no-cone "${patterns[@]}"
  size
}

case "${1:-}" in
  narrow) shift; narrow "$@" ;;
  widen) git sparse-checkout disable && size ;;
  size) size ;;
  *) echo "usage: bash benchmarks/device_tree.sh narrow [KEEP...] | widen | size" >&2; exit 2 ;;
esac
