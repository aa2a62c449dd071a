#!/usr/bin/env bash
# Times the full-size drop-weight test (issue 6's bar: 15 drops at h_d = 150 mm with the mat in
# under 15 minutes on 2 cores) or its reduced size (about a minute), docs/validation.md, Speed.
#   bash scripts/bench-drop.sh            # full: examples/paper/with_mat_h150.impact
#   bash scripts/bench-drop.sh reduced    # examples/paper/bench_reduced.impact (150 mm, 2 drops)
#   bash scripts/bench-drop.sh bonded     # examples/paper/with_mat_h150_bonded.impact (hours)
# Prints wall and CPU time and the per-drop lines; results in out/bench-drop-<size>.h5.
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-full}
threads=${THREADS:-2}
case "$size" in
  full) script=examples/paper/with_mat_h150.impact ;;
  reduced) script=examples/paper/bench_reduced.impact ;;
  bonded) script=examples/paper/with_mat_h150_bonded.impact ;;
  *) echo "usage: $0 [full|reduced|bonded]" >&2; exit 2 ;;
esac
bash scripts/setup.sh
# The profile of scripts/run-example.sh (fat LTO, one codegen unit: about 0.9x the time of
# `release`, same results bit for bit); PROFILE=release builds faster.
profile=${PROFILE:-perf}
cargo build --profile "$profile" --locked --bin impact
target=${CARGO_TARGET_DIR:-target}
out=out/bench-drop-$size.h5
mkdir -p out
echo "bench-drop $size: $script, $threads thread(s), $(nproc) core(s), load $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/time -f "bench-drop $size: wall %e s, user %U s, system %S s" \
  "$target/$profile/impact" run "$script" -o "$out" --threads "$threads"
