#!/usr/bin/env bash
# VTK's own reader on isoscatter's .vtp output: `pip install vtk` in a venv (cached in
# target/vtk-venv), a data.csv made here, `isoscatter extract` to .vtp points and mesh, and
# scripts/vtk_check.py reading both with vtkXMLPolyDataReader (point count, vertex cells,
# triangles, the Normals, radius and value arrays). Needs python3 with venv and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=target/vtk-venv
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import vtkmodules.vtkIOXML" 2>/dev/null; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q vtk
fi
DIR=target/vtk-check
rm -rf "$DIR" && mkdir -p "$DIR"
# 8,000 points on a jittered grid, valued by the distance to the centre of the unit cube
"$VENV/bin/python" - "$DIR/data.csv" <<'PY'
import random, sys
random.seed(1)
with open(sys.argv[1], "w") as f:
    f.write("x,y,z,value\n")
    for i in range(20):
        for j in range(20):
            for k in range(20):
                x, y, z = [(c + 0.5 + 0.4 * (random.random() - 0.5)) / 20 for c in (i, j, k)]
                f.write(f"{x},{y},{z},{((x-.5)**2 + (y-.5)**2 + (z-.5)**2) ** .5}\n")
PY
# The CLI as the test suite built it (`--workspace`: with `cargo run -p isoscatter-cli` Cargo
# would resolve that package's features alone and build the dependencies again).
cargo build -q --profile test-release --workspace --bins
isoscatter="${CARGO_TARGET_DIR:-target}/test-release/isoscatter"
"$isoscatter" extract "$DIR/data.csv" --iso 0.3 \
    -o "$DIR/surface.vtp" --mesh "$DIR/mesh.vtp" --report "$DIR/report.json"
"$VENV/bin/python" scripts/vtk_check.py "$DIR/report.json"
# Float64 where asked for (what --precision auto picks for data far from the origin)
"$isoscatter" -q extract "$DIR/data.csv" --iso 0.3 \
    -o "$DIR/surface64.vtp" --precision double --report "$DIR/report64.json"
"$VENV/bin/python" scripts/vtk_check.py "$DIR/report64.json"
# and the other way: VTK's writers in every mode, read by isoscatter
mkdir -p "$DIR/written"
"$VENV/bin/python" scripts/vtk_check.py write "$DIR/written" >/dev/null
n=0
for f in "$DIR"/written/*; do
    out=$("$isoscatter" info "$f" --value rho)
    grep -q "points               1000 " <<<"$out" || { echo "$f: $out"; exit 1; }
    n=$((n + 1))
done
echo "isoscatter read all $n files VTK wrote (.vtp and .vtu; ascii, base64, raw; zlib or none; UInt32 or UInt64 headers)"
