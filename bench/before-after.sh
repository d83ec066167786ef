#!/usr/bin/env bash
# Speed of this checkout against an earlier revision, measured in one run on
# one machine: the same criterion benchmarks (bench/before-after-bench.rs,
# the part of benches/physics.rs that builds against both, over the old
# revision's benches/physics.rs; this checkout's own) run alternately,
# twice each, and `simulate` of the paper's four scenarios, best of 3.
#
#   bash bench/before-after.sh [REV]     (default: 1c7599a, before the exact
#                                          attitude feedforward)
#
# Prints Markdown tables. Takes about 10 minutes on 2 cores (two release
# builds that share one target directory, then the runs).
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:-1c7599a}
work=$(mktemp -d)
trap 'git worktree remove --force "$work/old" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target/before-after}
filter='rk4_step_full_model/(none|taut)/(5|100)$|controller_eval_full_model/(taut|flexible)/5$'

build() { # $1: source dir, $2: name
    local exe
    exe=$(cd "$1" && cargo bench -j2 --bench physics --no-run --message-format=json 2>"$work/build-$2.log" |
        python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "physics":
        print(m["executable"])')
    if [ -z "$exe" ]; then
        echo "the benchmarks did not build against $2 ($1):" >&2
        grep -E -A8 '^error' "$work/build-$2.log" | head -40 >&2
        exit 1
    fi
    cp "$exe" "$work/bench-$2"
    (cd "$1" && cargo build -j2 --release --quiet)
    cp "$CARGO_TARGET_DIR/release/tetherquad" "$work/tetherquad-$2"
}

git worktree add --quiet --detach "$work/old" "$rev"
cp bench/before-after-bench.rs "$work/old/benches/physics.rs"
build "$work/old" old
build . new

echo "criterion medians, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs):"
echo
echo "| benchmark | $rev, run 1 | this, run 1 | $rev, run 2 | this, run 2 |"
echo "|---|---|---|---|---|"
for v in old new old new; do
    "$work/bench-$v" --bench "$filter" --warm-up-time 1 --measurement-time 3 --noplot 2>/dev/null |
        grep -E '^(rk4|controller)|time:' | paste - - | awk '{print $1 "\t" $5 " " $6}' >"$work/$v.$RANDOM.tsv"
done
python3 - "$work" "$rev" <<'EOF'
import glob, sys, os
work, rev = sys.argv[1], sys.argv[2]
files = sorted(glob.glob(f"{work}/*.tsv"), key=os.path.getmtime)
cols = [dict(l.rstrip("\n").split("\t") for l in open(f)) for f in files]
for name in cols[0]:
    print(f"| `{name}` | " + " | ".join(c.get(name, "–") for c in cols) + " |")
EOF
echo
echo "\`simulate\` of the paper's scenarios (whole process, CSV every step), best of 3:"
echo
echo "| scenario | $rev (s) | this (s) |"
echo "|---|---|---|"
for f in assets/scenarios/fig*.toml; do
    best() {
        python3 - "$1" "$f" "$work/out.csv" <<'EOF'
import subprocess, sys, time
ts = []
for _ in range(3):
    t0 = time.perf_counter()
    subprocess.run([sys.argv[1], "simulate", sys.argv[2], "--out", sys.argv[3]], check=True)
    ts.append(time.perf_counter() - t0)
print(f"{min(ts):.3f}")
EOF
    }
    echo "| \`$(basename "$f")\` | $(best "$work/tetherquad-old") | $(best "$work/tetherquad-new") |"
done
