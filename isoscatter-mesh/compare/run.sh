#!/bin/sh
# Builds the CGAL and the Rust side of the Delaunay3 comparison, runs each RUNS times
# (default 2, interleaved) and prints a side-by-side table of medians (see README.md).
# Environment: CARGO_TARGET_DIR (default ./target), RUNS, CXX (default g++), CXXFLAGS (default -O2).
set -eu
cd "$(dirname "$0")"
RUNS=${RUNS:-2}
CXX=${CXX:-g++}
CXXFLAGS=${CXXFLAGS:--O2}
TARGET=${CARGO_TARGET_DIR:-$PWD/target}
mkdir -p build
$CXX -std=c++17 $CXXFLAGS -DNDEBUG -o build/cgal_delaunay cgal_delaunay.cpp -lgmp -lmpfr
CARGO_TARGET_DIR=$TARGET cargo build --release --quiet
rm -f build/run-*.txt
i=1
while [ "$i" -le "$RUNS" ]; do
  echo "run $i/$RUNS ..." >&2
  "$TARGET/release/delaunay-compare" build/points.bin >> build/run-ours.txt
  ./build/cgal_delaunay build/points.bin >> build/run-cgal.txt
  i=$((i + 1))
done
cat build/run-ours.txt build/run-cgal.txt | awk '
  # Fields: mode group n reps us sets/s cells [mismatches]
  { k = $2 " " $3; key[k] = 1; m = $1
    cnt[m, k]++; t[m, k, cnt[m, k]] = $5; cells[m, k] = $7
    if (m != "ours") mis[m, k] = $8
    if (!(k in order)) { order[k] = ++nk; keys[nk] = k } }
  function med(m, k,   n, i, j, a, x) {
    n = cnt[m, k]; if (n == 0) return -1
    for (i = 1; i <= n; i++) a[i] = t[m, k, i]
    for (i = 2; i <= n; i++) { x = a[i]; for (j = i - 1; j >= 1 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x }
    return (n % 2) ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
  function fmt(x) { return x < 0 ? "-" : (x >= 10000 ? sprintf("%.0f", x) : sprintf("%.1f", x)) }
  function ratio(a, b) { return (a < 0 || b < 0) ? "-" : sprintf("%.2f", a / b) }
  END {
    printf "%-8s %7s | %10s %10s %10s | %9s %9s | %10s %10s %6s\n", "set", "n", "ours us", "cgal-rng", "cgal-1by1", "rng/ours", "1by1/ours", "ours tets", "cgal cells", "mism"
    for (i = 1; i <= nk; i++) {
      k = keys[i]; split(k, f, " ")
      o = med("ours", k); r = med("cgal-range", k); b = med("cgal-1by1", k)
      mm = mis["cgal-range", k]; if (("cgal-1by1", k) in mis) mm = mm "/" mis["cgal-1by1", k]
      printf "%-8s %7s | %10s %10s %10s | %9s %9s | %10s %10s %6s\n", f[1], f[2], fmt(o), fmt(r), fmt(b), ratio(r, o), ratio(b, o), cells["ours", k], cells["cgal-range", k], mm
    }
    print "us = microseconds of thread CPU time per set (median of runs); ratio > 1: ours is faster."
    print "mism = distinct sets (of 64) whose finite tet count differs from ours (range/1by1)."
  }'
