#!/usr/bin/env bash
# Reproduces docs/figures/ (the README's gallery) from the shipped scenarios.
set -euo pipefail
cd "$(dirname "$0")/.."
# BIN=target/debug/tetherquad uses a built binary (the figures are the same
# bits in either profile); the default builds the release one.
if [ -n "${BIN:-}" ]; then bin=("$BIN"); else bin=(cargo run --release --quiet --); fi
mkdir -p docs/figures
s=assets/scenarios
"${bin[@]}" plot $s/fig2-taut-n1.toml --out docs/figures/fig2.png --panels snapshots,position,eq,er,tension --snapshots 0,0.9,2,6
"${bin[@]}" plot $s/fig3-taut-n5-T10.toml --out docs/figures/fig3.png --panels snapshots,links,lateral,tension --snapshots 0,0.9,6
"${bin[@]}" plot $s/fig4-taut-n5-T20.toml --out docs/figures/fig4.png --panels snapshots,links,lateral,tension --snapshots 0,0.9,6
"${bin[@]}" plot $s/fig5-flexible-n5.toml --out docs/figures/fig5.png --panels snapshots,position,eq,links --snapshots 0,1,2.5,10
"${bin[@]}" plot $s/fig3-taut-n5-T10.toml $s/fig4-taut-n5-T20.toml --out docs/figures/fig3-vs-fig4.png --panels lateral,tension
"${bin[@]}" plot $s/fig3-taut-n5-T10.toml $s/fig4-taut-n5-T20.toml --out docs/figures/fig3-vs-fig4.svg --panels lateral,tension
# SPEC §6: Fig. 3's vehicle in a gusty crosswind, and Fig. 5 from a heaving ship.
"${bin[@]}" plot $s/wind-taut-n5.toml --out docs/figures/wind-taut-n5.png --panels snapshots,lateral,tension,wind,eq --snapshots 0,3,8
"${bin[@]}" plot $s/ship-flexible-n5.toml --out docs/figures/ship-flexible-n5.png --panels snapshots,position,links,wind --snapshots 0,2.5,10
"${bin[@]}" plot $s/slack-elastic-n20.toml --out docs/figures/slack-elastic-n20.png --panels snapshots,winch,tension,position --snapshots 0,2,4,9,12
"${bin[@]}" plot $s/takeoff-winch-n10.toml --out docs/figures/takeoff-winch-n10.png --panels snapshots,winch,position,tension --snapshots 0,3,18,30,46
# SPEC §9 (beyond the paper): Fig. 5 in the gusty crosswind without and with
# integral action; Fig. 5 on measured states with rotors that lag, over the
# controller's rate and the links' noise (one sweep, one plot).
"${bin[@]}" plot $s/wind-flexible-n5.toml $s/wind-integral-n5.toml --out docs/figures/wind-integral.png --panels position,tension --panel-height 420
"${bin[@]}" sweep $s/noisy-flexible-n5.toml --set sensors.rate=50,100,200,500,1000 --set sensors.link_noise=0.0,0.002,0.005,0.01 --out docs/figures/noisy-flexible-sweep.csv
"${bin[@]}" plot docs/figures/noisy-flexible-sweep.csv --metrics final_position_error,max_moment --out docs/figures/noisy-flexible-sweep.png --panel-height 300
