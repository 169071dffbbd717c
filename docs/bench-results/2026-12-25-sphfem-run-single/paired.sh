#!/bin/bash
cd /work/main
out=/tmp/paired; rm -rf $out; mkdir -p $out
for rep in 1 2 3; do
  for which in old new; do
    bin=$([ $which = old ] && echo /tmp/oldbuild/examples/sphfem-run || echo build/examples/sphfem-run)
    OMP_NUM_THREADS=1 $bin examples/scenes/quick_plate.json --quick --end-time 0.3 --threads 1 --no-plots --out $out/q-$rep-$which > $out/q-$rep-$which.log 2>&1
    echo "quick_plate $rep $which $(/usr/bin/python3 -c "import json; print(json.load(open('$out/q-$rep-$which/summary.json'))['wall_time_s'])")" >> $out/times.txt
  done
done
for rep in 1 2; do
  for which in old new; do
    bin=$([ $which = old ] && echo /tmp/oldbuild/examples/sphfem-run || echo build/examples/sphfem-run)
    OMP_NUM_THREADS=1 $bin examples/scenes/plate_10mm_damped.json --end-time 0.1 --threads 1 --no-plots --out $out/p-$rep-$which > $out/p-$rep-$which.log 2>&1
    echo "plate_10mm_damped $rep $which $(/usr/bin/python3 -c "import json; print(json.load(open('$out/p-$rep-$which/summary.json'))['wall_time_s'])")" >> $out/times.txt
  done
done
echo fin >> $out/times.txt
