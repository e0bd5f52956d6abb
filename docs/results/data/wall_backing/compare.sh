#!/usr/bin/env bash
# The walls' backing lines (engine 10) against engine 9 at S 20: 12 runs (N 300, H 15, 3 strain,
# overlap_limit 1 so that the validity bound stops nothing), each with both binaries, then which
# results are bit-identical. Usage: compare.sh ENGINE9_BINARY ENGINE10_BINARY [OUT_DIR]
# (build engine 9 from a commit before "engine 10: the walls' backing lines"). About 10 minutes.
set -euo pipefail
old=$1 new=$2 out=${3:-wall_backing_out}
mkdir -p "$out"
for I in 0.001 0.003 0.01 0.03 0.1 0.2; do for mu in 0 0.4; do for e in old new; do
  binary=$old; [ $e = new ] && binary=$new
  f=$out/r_${I}_${mu}_$e.json
  [ -s "$f" ] || nice -n 19 "$binary" simulate --S 20 --I $I --mu-p $mu --grains 300 --height 15 --overlap-limit 1 \
    --transient-strain 1 --min-strain 2 --max-strain 3 --rel-tol 0 --no-gamma-pdf --json > "$f" 2>/dev/null || true
done; done; done
python3 - "$out" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
for old in sorted(out.glob("r_*_old.json")):
    a, b = json.loads(old.read_text()), json.loads(old.with_name(old.name.replace("_old", "_new")).read_text())
    differs = [k for k in a if a.get(k) != b.get(k) and "second" not in k and "time" not in k and k != "version"]
    left = [r["status"] for r in (a, b) if "left the cell" in r.get("message", "")]
    print(old.name[2:-9], "identical" if not differs else f"differs (mu {a.get('mu')} +- {a.get('mu_err')} -> "
          f"{b.get('mu')} +- {b.get('mu_err')})", "GRAIN LEFT THE CELL" if left else "")
PY
