# Sourced by the regressions that run the built tools on a scratch dataset, after
# `name=<script name>` and with the build folder as "$1": sets root, build, python, sim, slam,
# eval, vocab and work (a scratch folder under the build, removed on exit), defines
# run LOG COMMAND... (the command's output into LOG, shown and exit 1 on failure), and exits 77
# when a prerequisite is missing.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$1
python=/usr/bin/python3
sim=$build/sim/loopbench-sim
slam=$build/slam/loopbench-slam
eval=$build/eval/loopbench-eval
vocab=$root/scenes/vocab/default.vocab
for file in "$sim" "$slam" "$eval" "$python"; do
  [[ -x $file ]] || { echo "$name: missing $file" >&2; exit 77; }
done
[[ -f $vocab ]] || { echo "$name: missing $vocab" >&2; exit 77; }
mkdir -p "$build/tests/regression"
work=$(mktemp -d "$build/tests/regression/$name.XXXXXX"); trap 'rm -rf "$work"' EXIT
run() { local log=$1; shift; "$@" >"$log" 2>&1 || { cat "$log"; exit 1; }; }
