#!/usr/bin/env bash
# Fingerprints of every result the engine produces, for refactors that must change none:
# each shipped scenario run with its own controller and with every loop closure design
# (the recording's CSV and the summary, less the speed line), the default scheme and the
# thesis' (rk4 at 50 µs), and the graded table of `tvc run --all` (less the timing lines).
#
#   scripts/identity.sh [TVC_BINARY] > fingerprints.txt   # then diff two of them
#
# Builds the release `tvc` when no binary is named. Writes only under a temporary folder.
set -euo pipefail
cd "$(dirname "$0")/.."
tvc=${1:-}
if [ -z "$tvc" ]; then cargo build --release -q -p tvc-tui --bin tvc; tvc=target/release/tvc; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in assets/scenarios/*.toml; do
    name=$(basename "$s" .toml)
    own=$(sed -n 's/^controller = "\(.*\)"/\1/p' "$s" | head -1)
    for ctl in $(printf '%s\n' "$own" ilcu flcu feedback_linearized | awk '!seen[$0]++'); do
        v="$tmp/$name.$ctl.toml"
        sed "0,/^controller = \".*\"/s//controller = \"$ctl\"/" "$s" > "$v"
        for scheme in default rk4; do
            extra=()
            [ "$scheme" = rk4 ] && extra=(--scheme rk4 --dt 5e-5)
            out=$("$tvc" run "$v" --csv "$tmp/r.csv" "${extra[@]}" 2>&1 | sed "s|$tmp|TMP|g" | grep -v -e '^speed:' -e 'wall' || true)
            printf '%s %s %s csv=%s out=%s\n' "$name" "$ctl" "$scheme" \
                "$( [ -f "$tmp/r.csv" ] && sha256sum < "$tmp/r.csv" | cut -c1-16 || echo none)" \
                "$(printf '%s' "$out" | sha256sum | cut -c1-16)"
            rm -f "$tmp/r.csv"
        done
    done
done
# The table less its wall-time column (found by its header, "wall (s)") and the closing
# timing line.
"$tvc" run --all assets/scenarios --jobs 2 2>/dev/null | grep '^|' | awk -F'|' -v OFS='|' '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^ *wall/) wall = i }
    { if (wall) $wall = ""; print }' | sha256sum | sed 's/^/graded table: /'
