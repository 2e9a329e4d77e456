#!/bin/sh
# A/B wall time of the derivative: two derivative_loop binaries run alternately (A B, then
# B A, ...), each run the median and fastest of BATCHES batches of N. Prints each round's
# medians and B/A, then the median of the rounds' ratios (the host drifts: only pairs
# taken together compare) and the ratio of the fastest batches seen (the least disturbed).
#
#     scripts/ab_derivative.sh OLD_BINARY NEW_BINARY [ROUNDS] [BATCHES] [N]
set -eu
a=$1 b=$2 rounds=${3:-30} batches=${4:-3} n=${5:-200000}
run() { "$1" "$n" "$batches" | sed 's/median \([0-9.]*\) ns, fastest \([0-9.]*\) ns.*/\1 \2/'; }
out=$(mktemp)
i=0
while [ "$i" -lt "$rounds" ]; do
    if [ $((i % 2)) -eq 0 ]; then ra=$(run "$a"); rb=$(run "$b"); else rb=$(run "$b"); ra=$(run "$a"); fi
    echo "$ra $rb" >>"$out"
    i=$((i + 1))
done
awk '{ r = $3 / $1; printf "round %d: A %.1f ns, B %.1f ns, B/A %.4f\n", NR - 1, $1, $3, r }' "$out"
awk '{ print $3 / $1 }' "$out" | sort -n | awk '{ r[NR] = $1 } END {
    m = (NR % 2) ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2
    printf "median B/A %.4f over %d rounds (quartiles %.4f, %.4f)\n", m, NR, r[int((NR + 3) / 4)], r[int((3 * NR + 3) / 4)] }'
awk 'NR == 1 { fa = $2; fb = $4 } { if ($2 < fa) fa = $2; if ($4 < fb) fb = $4 } END {
    printf "fastest A %.1f ns, B %.1f ns, B/A %.4f\n", fa, fb, fb / fa }' "$out"
rm -f "$out"
