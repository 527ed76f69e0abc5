#!/usr/bin/env bash
# `keelson hinf` on an order-20 plant (W_S, W_U, W_T: augmented order 22) as a whole process,
# beside Octave's mixsyn on the same matrices, alternating the two programs (issue #25 item 2).
# Prints the median user + system CPU seconds of each over N runs (default 7). Octave with
# octave-control is a measuring anchor only (never a dependency of keelson): install it by hand,
# `apt-get install octave octave-control`.
#   bash benchmarks/anchors/hinf_process.sh [build/cli/keelson] [N]
# The plant (hinf_order20_plant.json) is 10 modes, w_n = 0.1..10 rad/s, zeta = 0.05..0.5, under a
# random similarity (numpy seed 20); Octave reads the same JSON numbers through hinf_order20.m.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
keelson="${1:-build/cli/keelson}"
runs="${2:-7}"
cpu() { /usr/bin/time -f "%U %S" "$@" 2>&1 >/dev/null | tail -1 | awk '{print $1 + $2}'; }
median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
k=() o=()
for _ in $(seq "$runs"); do
  k+=("$(cpu "$keelson" hinf --plant "$here/hinf_order20_plant.json" --ws "$here/hinf_order20_ws.json" \
    --wu "$here/hinf_order20_wu.json" --wt "$here/hinf_order20_wt.json" --json)")
  o+=("$(cd "$here" && cpu octave-cli -q --eval hinf_order20)")
done
echo "keelson hinf: $(printf '%s\n' "${k[@]}" | median) s CPU (median of $runs)"
echo "octave mixsyn: $(printf '%s\n' "${o[@]}" | median) s CPU (median of $runs)"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
