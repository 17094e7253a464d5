#!/usr/bin/env bash
# Pressure iterations per step against the particle count (issue 6): the Lobovsky dam break
# at several spacings, 2D and 3D, 10 steps from rest, the CG backends at tolerance 1e-8
# (Jacobi CG only up to ~10^5 particles: at 10^6 its thousands of iterations take hours here).
#   bash tools/bench-scaling.sh [THREADS] [DIMS, e.g. "3"; default "2 3"]
# Prints the `mps bench` lines; peak RSS from /usr/bin/time.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
threads="${1:-2}"
dims="${2:-2 3}"
mps=target/release/mps
cargo build --release -q
mkdir -p runs/bench-scaling
steps=10
# dim, l0, the solvers (Jacobi CG only where its iterations stay in the hundreds)
for spec in "2 0.0054 cg-sa cg-amg cg-jacobi" "2 0.0017 cg-sa cg-amg cg-jacobi" "2 0.00054 cg-sa cg-amg" \
  "3 0.0075 cg-sa cg-amg cg-jacobi" "3 0.0035 cg-sa cg-amg"; do
  set -- $spec
  dim=$1 l0=$2
  shift 2
  kinds="$*"
  case " $dims " in *" $dim "*) ;; *) continue ;; esac
  # the Courant step from rest: 0.2 l0 / sqrt(g 0.3)
  end=$(python3 -c "print($steps * 0.2 * $l0 / (9.81 * 0.3) ** 0.5)")
  case_file=runs/bench-scaling/dam-break-${dim}d.toml
  if [ "$dim" = 2 ]; then
    $mps show dam-break-lobovsky > "$case_file"
  else
    $mps show dam-break-lobovsky | python3 -c '
import sys
s = sys.stdin.read()
s = s.replace("dim = 2", "dim = 3").replace("width = 0.0", "width = 0.15").replace("height = 0.6", "height = 0.4")
s = s.replace("min = [0.0, 0.0]", "min = [0.0, 0.0, 0.0]").replace("max = [0.6, 0.3]", "max = [0.6, 0.15, 0.3]")
# the 2D pressure sensor (the last table) has no 3D position: drop it
s = s.split("[[probes.pressure]]")[0]
sys.stdout.write(s)' > "$case_file"
  fi
  for kind in $kinds; do
    echo "== ${dim}D l0 = $l0, $kind"
    /usr/bin/time -f "peak RSS %M KiB, wall %e s" $mps bench "$case_file" --set l0=$l0 --set end_time=$end \
      --set method.solver.kind=$kind --threads "$threads" 2>&1 | grep -v "^case"
  done
done
