#!/bin/bash
# A B B A interleave of auvsim bench paging; A = base (HEAD e918493), B = this branch
out=/tmp/g9_ab; mkdir -p $out
i=0
for side in A B B A; do
  i=$((i+1))
  bin=/tmp/g9_A_auvsim; [ $side = B ] && bin=/tmp/g9_B_auvsim
  echo "# run $i side $side start $(date -u +%H:%M:%S) $(uptime)" > $out/run$i.$side.txt
  $bin bench paging >> $out/run$i.$side.txt 2>&1
  echo "# end $(date -u +%H:%M:%S) $(uptime)" >> $out/run$i.$side.txt
done
