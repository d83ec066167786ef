#!/usr/bin/env bash
# Speed of this checkout against an earlier revision, measured in one run on
# one machine: the same criterion benchmarks (bench/before-after-bench.rs,
# the part of benches/physics.rs that builds against both, over the old
# revision's benches/physics.rs; this checkout's own) run alternately,
# twice each, `simulate` of the paper's four scenarios in turns, best of
# 5, and, with valgrind installed, the instructions each `simulate` runs
# (callgrind: the same count on every run, whatever else the machine does).
#
#   bash bench/before-after.sh [REV]     (default: 1c7599a, before the exact
#                                          attitude feedforward)
#
# Prints Markdown tables. Takes about 15 minutes on 2 cores (two release
# builds that share one target directory, then the runs); the old
# revision's binaries are kept under the target directory's keep/ for the
# next run against the same revision.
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

keep="$CARGO_TARGET_DIR/keep/$(git rev-parse "$rev")"
if [ -x "$keep/bench-old" ] && [ -x "$keep/tetherquad-old" ]; then
    cp "$keep/bench-old" "$keep/tetherquad-old" "$work/"
else
    git worktree add --quiet --detach "$work/old" "$rev"
    cp bench/before-after-bench.rs "$work/old/benches/physics.rs"
    build "$work/old" old
    mkdir -p "$keep" && cp "$work/bench-old" "$work/tetherquad-old" "$keep/"
fi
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
echo "\`simulate\` of the paper's scenarios (whole process, CSV every step), in turns, best of 5:"
echo
echo "| scenario | $rev (s) | this (s) | ratio |"
echo "|---|---|---|---|"
for f in assets/scenarios/fig*.toml; do
    python3 - "$work/tetherquad-old" "$work/tetherquad-new" "$f" "$work/out.csv" <<'EOF'
import os, subprocess, sys, time
old, new, scenario, out = sys.argv[1:]
ts = {old: [], new: []}
for _ in range(5):
    for exe in (old, new):
        t0 = time.perf_counter()
        subprocess.run([exe, "simulate", scenario, "--out", out], check=True)
        ts[exe].append(time.perf_counter() - t0)
a, b = min(ts[old]), min(ts[new])
print(f"| `{os.path.basename(scenario)}` | {a:.3f} | {b:.3f} | {b / a:.2f}× |")
EOF
done
if command -v valgrind >/dev/null 2>&1; then
    echo
    echo "Instructions of the same runs (valgrind --tool=callgrind, millions):"
    echo
    echo "| scenario | $rev | this | ratio |"
    echo "|---|---|---|---|"
    for f in assets/scenarios/fig*.toml; do
        count() {
            valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" "$1" simulate "$f" --out "$work/out.csv" 2>&1 |
                sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
        }
        a=$(count "$work/tetherquad-old")
        b=$(count "$work/tetherquad-new")
        python3 -c "import sys; a, b = int(sys.argv[2]), int(sys.argv[3]); print(f'| \`{sys.argv[1]}\` | {a / 1e6:.0f} | {b / 1e6:.0f} | {b / a:.3f}× |')" "$(basename "$f")" "$a" "$b"
    done
fi
