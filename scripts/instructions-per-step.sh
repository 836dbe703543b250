#!/usr/bin/env bash
# Instructions per engine step (and per recorded CSV and MCAP row) for a scenario, counted by
# valgrind's callgrind: two run lengths are differenced so that start-up drops out.
#
#   scripts/instructions-per-step.sh [SCENARIO.toml] [SHORT_S] [LONG_S] [-- TVC_RUN_ARGS...]
#
# defaults: assets/scenarios/flight-pitch-step.toml, 0.5 s and 1.5 s, the scenario's own
# scheme and step; e.g. `-- --scheme rk4 --dt 5e-5` for the thesis' engine. Prints the
# instructions per step and per simulated 50 µs (what compares schemes of different steps).
# Installs valgrind (apt) when it is missing; builds the release `tvc` first, unless TVC names
# the binary to count (e.g. TVC=target/debug/tvc, the test profile's, to compare two changes).
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
while (($#)) && [ "$1" != "--" ]; do args+=("$1"); shift; done
(($#)) && shift # the "--"
extra=("$@")
scenario=${args[0]:-assets/scenarios/flight-pitch-step.toml}
short=${args[1]:-0.5}
long=${args[2]:-1.5}
if ! command -v valgrind >/dev/null; then
    echo "valgrind missing: installing it" >&2
    if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
    else sudo apt-get update -qq && sudo apt-get install -y -qq valgrind >/dev/null; fi
fi
tvc=${TVC:-target/release/tvc}
[ -n "${TVC:-}" ] || cargo build --release -q -p tvc-tui
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() { # duration [extra args] -> total instructions (Ir) and steps
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$tvc" run "$scenario" --duration "$1" "${extra[@]}" "${@:2}" >"$tmp/out" 2>"$tmp/err"
    local ir steps
    ir=$(grep -E '^(summary|totals):' "$tmp/cg" | head -1 | awk '{print $2}')
    steps=$(sed -n 's/^simulated: .* in \([0-9]*\) steps.*/\1/p' "$tmp/out")
    step_us=$(sed -n 's/^simulated: .* steps of \([0-9.]*\) µs.*/\1/p' "$tmp/out")
    echo "$ir $steps $step_us"
}
read -r ir_s steps_s step_us < <(count "$short")
read -r ir_l steps_l _ < <(count "$long")
per_step=$(( (ir_l - ir_s) / (steps_l - steps_s) ))
read -r ir_sc _ < <(count "$short" --csv "$tmp/short.csv")
read -r ir_lc _ < <(count "$long" --csv "$tmp/long.csv")
rows_s=$(( $(wc -l < "$tmp/short.csv") - 1 ))
rows_l=$(( $(wc -l < "$tmp/long.csv") - 1 ))
per_row=$(( ((ir_lc - ir_sc) - (ir_l - ir_s)) / (rows_l - rows_s) ))
read -r ir_sm _ < <(count "$short" --record "$tmp/short.mcap")
read -r ir_lm _ < <(count "$long" --record "$tmp/long.mcap")
per_mcap=$(( ((ir_lm - ir_sm) - (ir_l - ir_s)) / (rows_l - rows_s) ))
echo "scenario: $scenario"
echo "instructions per step: $per_step ($steps_s and $steps_l steps of $step_us µs)"
awk -v s="$per_step" -v us="$step_us" 'BEGIN { printf "instructions per simulated 50 µs: %.0f\n", s * 50 / us }'
echo "instructions per CSV row: $per_row ($rows_s and $rows_l rows)"
awk -v s="$per_step" -v r="$per_row" -v n="$(( (steps_l - steps_s) / (rows_l - rows_s) ))" \
    'BEGIN { printf "recording at one row per %d steps: %.1f %% of all instructions, most on the writer thread, which runs on a second core (wall time: docs/performance.md)\n", n, 100 * r / (r + n * s) }'
echo "instructions per MCAP row: $per_mcap"
awk -v s="$per_step" -v r="$per_mcap" -v n="$(( (steps_l - steps_s) / (rows_l - rows_s) ))" \
    'BEGIN { printf "MCAP recording at one row per %d steps: %.1f %% of the simulation'"'"'s instructions\n", n, 100 * r / (n * s) }'
awk -v s="$per_step" -v r="$per_row" -v n="$(( (steps_l - steps_s) / (rows_l - rows_s) ))" \
    'BEGIN { printf "CSV recording at one row per %d steps: %.1f %% of the simulation'"'"'s instructions\n", n, 100 * r / (n * s) }'
