#!/usr/bin/env bash
# The wind study of the README (docs/figures/wind.png): RMS lateral
# deviation of x_1, x_3 and the tension range against the mean crosswind
# speed, for the taut controller at T_d = 10 and 20 N and for the flexible
# controller, each with Dryden gusts of 1.5 m/s (seed 7), a 4 mm tether and
# a vehicle drag area of 0.02 m². Reruns everything from the shipped
# scenarios with `sweep`, then draws the figure with `plot`.
# BIN=path/to/tetherquad uses that binary instead of `cargo run --release`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${BIN:-}" ]; then bin=("$BIN"); else bin=(cargo run --release --quiet --); fi
s=assets/scenarios
out=docs/figures
mkdir -p "$out"
speeds=0,1.5,3,4.5,6,7.5,9,10.5,12,13.5,15
"${bin[@]}" sweep $s/wind-taut-n5.toml --set environment.wind.speed=$speeds \
    --set controller.taut.tension=10,20 --out "$out/wind-taut.csv"
"${bin[@]}" sweep $s/wind-flexible-n5.toml --set environment.wind.speed=$speeds \
    --out "$out/wind-flexible.csv"
"${bin[@]}" plot "$out/wind-taut.csv" "$out/wind-flexible.csv" --out "$out/wind.png" --width 1100 --panel-height 300
