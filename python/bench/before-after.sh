#!/usr/bin/env bash
# Issue 23's simulate_many figure for the Python package of another
# revision and for this checkout's installed one (`pip install ./python`),
# in turns, twice each, on the same machine:
#
#   bash python/bench/before-after.sh [REV] [bench.py arguments…]
#   BENCH=vec_env.py bash python/bench/before-after.sh REV [vec_env.py arguments…]
#
# REV (default 2e60aa3, the last commit before the lanes) is built once as
# a wheel from a git worktree under target/before-after/ (sharing the
# Python crate's target directory, so only the two tetherquad crates
# compile), unpacked there, and put first on PYTHONPATH for its turns.
# Default arguments: the issue's setting, 64 rollouts of 1 s at dt = 1e-3
# on 2 threads, n = 5 and 20, best of 5.
set -euo pipefail
rev=${1:-2e60aa3}
shift || true
args=("$@")
bench=${BENCH:-bench.py}
if [ ${#args[@]} -eq 0 ] && [ "$bench" = bench.py ]; then
    args=(--batch 64 --dt 1e-3 --n 5 20 --threads 2 --tries 5)
fi
root=$(git rev-parse --show-toplevel)
py=${PYTHON:-python3}
case $py in */*) py=$(cd "$(dirname "$py")" && pwd)/$(basename "$py") ;; esac
keep=$root/target/before-after/py-$rev
if [ ! -d "$keep/pkg/tetherquad" ]; then
    tree=$root/target/before-after/tree-$rev
    [ -d "$tree" ] || git -C "$root" worktree add -f "$tree" "$rev"
    (cd "$tree/python" && CARGO_TARGET_DIR=$root/python/target/maturin \
        "$py" -m maturin build --release -o "$keep/wheel")
    mkdir -p "$keep/pkg"
    "$py" -m zipfile -e "$keep"/wheel/*.whl "$keep/pkg"
fi
for turn in 1 2; do
    echo "## turn $turn: $rev"
    PYTHONPATH=$keep/pkg "$py" "$root/python/bench/$bench" "${args[@]}"
    echo
    echo "## turn $turn: this checkout (the installed package)"
    "$py" "$root/python/bench/$bench" "${args[@]}"
    echo
done
