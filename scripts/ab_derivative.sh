#!/bin/sh
# A/B wall time of the derivative: two derivative_loop binaries run alternately (A, B,
# B, A, ...), each round a median of BATCHES batches of N; prints each round's medians
# and B/A, then the median of the rounds' ratios (the host drifts: only pairs compare).
#
#     scripts/ab_derivative.sh OLD_BINARY NEW_BINARY [ROUNDS] [BATCHES] [N]
set -eu
a=$1 b=$2 rounds=${3:-10} batches=${4:-15} n=${5:-200000}
med() { "$1" "$n" "$batches" | sed 's/median \([0-9.]*\) ns.*/\1/'; }
ratios=""
i=0
while [ "$i" -lt "$rounds" ]; do
    if [ $((i % 2)) -eq 0 ]; then ta=$(med "$a"); tb=$(med "$b"); else tb=$(med "$b"); ta=$(med "$a"); fi
    r=$(echo "$tb $ta" | awk '{printf "%.4f", $1 / $2}')
    echo "round $i: A $ta ns, B $tb ns, B/A $r"
    ratios="$ratios $r"
    i=$((i + 1))
done
echo "$ratios" | tr ' ' '\n' | grep . | sort -n | awk '{r[NR] = $1} END {m = (NR % 2) ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2; printf "median B/A %.4f over %d rounds (min %.4f, max %.4f)\n", m, NR, r[1], r[NR]}'
