#!/usr/bin/env bash
# Times the paper-size sample generation (issue 4's bar: under 5 minutes on 2 cores):
# examples/paper/make_sample.impact, run on a copy that saves to out/bench-sample.h5 so the
# bundled examples/paper/paper_sample.h5 stays as it is (docs/grains.md, Session 8).
#   bash scripts/bench-sample.sh          # THREADS=2 by default
# Extra `sample generate` keys for experiments go in SAMPLE_EXTRA, e.g.
#   SAMPLE_EXTRA="shake_cycles 25" bash scripts/bench-sample.sh
# Prints wall and CPU time and the stage trace (stderr) ending in the sample's line.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${THREADS:-2}
bash scripts/setup.sh
# The profile of scripts/run-example.sh (fat LTO, one codegen unit: about 0.9x the time of
# `release`, same results bit for bit); PROFILE=release builds faster.
profile=${PROFILE:-perf}
cargo build --profile "$profile" --locked --bin impact
target=${CARGO_TARGET_DIR:-target}
mkdir -p out
out=$(pwd)/out/bench-sample.h5
copy=examples/paper/.bench_make_sample.impact
trap 'rm -f "$copy"' EXIT
sed -e "s|sample save \"paper_sample.h5\"|sample save \"$out\"|" \
    -e "s|spheres 10 fill_volume 1 material ballast|spheres 10 fill_volume 1 material ballast ${SAMPLE_EXTRA:-}|" \
    examples/paper/make_sample.impact > "$copy"
grep -q "sample save \"$out\"" "$copy" || { echo "bench-sample: make_sample.impact changed; update this script" >&2; exit 1; }
echo "bench-sample: make_sample.impact ${SAMPLE_EXTRA:-}, $threads thread(s), $(nproc) core(s), load $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/time -f "bench-sample: wall %e s, user %U s, system %S s" \
  "$target/$profile/impact" run "$copy" -o out/bench-sample-results.h5 --threads "$threads"
