#!/usr/bin/env bash
# Hard contacts (docs/constraints.md, "Hard contacts"): the tapes of
# tests/constraints/contact_*.tape drive the vehicle at its top speed
# (1500 rpm, 1.885 m/s) into each pool wall, the pool floor, and the bay's
# sand, silt and rock, at every accepted step of rk4 (0.1, 0.05, 0.01 s).
# Prints the table docs/constraints.md shows and fails unless concrete, rock
# and sand are held within 2 cm and silt lets the hull in (0.05 to 0.45 m).
# Usage: contact_figures.sh AUVSIM_BINARY
set -u
AUVSIM=$1
D=$(dirname "$0")/constraints
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
printf "%-11s %-5s %-5s %-9s %8s %9s %12s\n" tape world dt material contacts "first t" "deepest m"
for t in pool_north pool_south pool_east pool_west pool_floor bay_sand bay_rock bay_silt; do
  w=pool; case $t in bay_*) w=bay;; esac
  for dt in 0.1 0.05 0.01; do
    if ! "$AUVSIM" run --tape "$D/contact_$t.tape" --world $w --dt $dt --events "$T/ev.csv" \
        >"$T/out" 2>"$T/err"; then
      echo "FAIL: $t at dt $dt did not run"; cat "$T/err"; fail=1; continue
    fi
    deep=$(sed -n 's/.*deepest penetration \([0-9.]*\) m.*/\1/p' "$T/out" "$T/err" | head -1)
    n=$(sed -n 's/.*: \([0-9]*\) contacts (.*/\1/p' "$T/out" "$T/err" | head -1)
    mat=$(awk -F, 'NR == 2 {print $7}' "$T/ev.csv")
    t0=$(awk -F, 'NR == 2 {print $1}' "$T/ev.csv")
    printf "%-11s %-5s %-5s %-9s %8s %9s %12s\n" "$t" $w $dt "${mat:-none}" "${n:-?}" "${t0:--}" "${deep:-?}"
    want=concrete; case $t in bay_sand) want=sand;; bay_rock) want=rock;; bay_silt) want=silt;; esac
    [ "$mat" = "$want" ] || { echo "FAIL: $t at dt $dt: first contact '$mat', not $want"; fail=1; }
    if [ "$want" = silt ]; then
      awk -v d="${deep:-9}" 'BEGIN {exit !(d >= 0.05 && d <= 0.45)}' ||
        { echo "FAIL: $t at dt $dt: silt let the hull in $deep m (want 0.05 .. 0.45)"; fail=1; }
    else
      awk -v d="${deep:-9}" 'BEGIN {exit !(d <= 0.02)}' ||
        { echo "FAIL: $t at dt $dt: $deep m into $want (at most 0.02)"; fail=1; }
    fi
  done
done
[ "$fail" = 0 ] && echo "contact_figures: ok"
[ "$fail" = 0 ]
