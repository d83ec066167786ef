#!/usr/bin/env bash
# The window's frame rate at 1280x800 with the panel and the plots, under
# Xvfb on whatever adapter wgpu picks (lavapipe on a machine without a GPU),
# as the app prints it at exit (frames after a warm-up of 10), presenting
# without waiting for the display's refresh (TETHERQUAD_VSYNC=off).
#
#   bash bench/window-fps.sh [-n FRAMES] [-r ROUNDS] [BINARY ...]
#
# Each binary (default: target/release/tetherquad) runs each scenario once
# per round, in turns, so that a machine's drift hits them alike; the last
# binary also runs with TETHERQUAD_PANEL_HZ=0 (side panels drawn every
# frame, no cache), and `render --size 1280x800` writes PNG frames of the
# same scenario (frames per wall second, the issue's yardstick: the window
# should be at least as fast). Compare binaries of two commits built one
# after the other on the same machine.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=300 rounds=2
while getopts "n:r:" o; do
    case $o in
        n) frames=$OPTARG ;;
        r) rounds=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
bins=("$@")
[ ${#bins[@]} -eq 0 ] && bins=(target/release/tetherquad)
command -v xvfb-run >/dev/null || { echo "xvfb-run is needed (apt-get install xvfb xauth)" >&2; exit 1; }
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/xdg-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
scenarios=(assets/scenarios/fig2-taut-n1.toml assets/scenarios/fig3-taut-n5-T10.toml bench/taut-n100.toml)
runs=()
for b in "${bins[@]}"; do runs+=("$b|"); done
last=${bins[${#bins[@]}-1]}
runs+=("$last|TETHERQUAD_PANEL_HZ=0")
fps() { # binary, env, scenario
    env TETHERQUAD_VSYNC=off ${2:+"$2"} xvfb-run -a -s "-screen 0 1280x800x24" "$1" "$3" --exit-after-frames "$frames" 2>&1 \
        | sed -n 's/.*: \([0-9.]*\) fps$/\1/p' | tail -1
}
pngs() { # binary, scenario: PNG frames per wall second of `render`
    local out; out=$(mktemp -d)
    local t0 t1
    t0=$(date +%s.%N)
    "$1" render "$2" --out "$out" --size 1280x800 --frames "$frames" --fps 30 >/dev/null 2>&1 || { rm -rf "$out"; return; }
    t1=$(date +%s.%N)
    local n; n=$(find "$out" -name 'frame_*.png' | wc -l)
    rm -rf "$out"
    awk -v n="$n" -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", n / (b - a) }'
}
declare -A result
for ((k = 1; k <= rounds; k++)); do
    for s in "${scenarios[@]}"; do
        for r in "${runs[@]}"; do
            f=$(fps "${r%%|*}" "${r#*|}" "$s")
            result["$s|$r"]+="${result["$s|$r"]:+, }${f:-failed}"
        done
        p=$(pngs "$last" "$s")
        result["$s|png"]+="${result["$s|png"]:+, }${p:-failed}"
    done
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
printf '| scenario |'
for r in "${runs[@]}"; do e=${r#*|}; printf ' %s%s |' "${r%%|*}" "${e:+ ($e)}"; done
printf ' %s render, PNG frames/s |\n' "$last"
printf '|---|'; for _ in "${runs[@]}"; do printf -- '---|'; done; printf -- '---|\n'
for s in "${scenarios[@]}"; do
    printf '| %s |' "$(basename "$s" .toml)"
    for r in "${runs[@]}"; do printf ' %s |' "${result["$s|$r"]}"; done
    printf ' %s |\n' "${result["$s|png"]}"
done
