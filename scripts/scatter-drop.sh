#!/usr/bin/env bash
# The scatter between packings (docs/validation.md, "Three packings"): for each seed, the
# paper sample of examples/paper/make_sample.impact made with that seed, then the h_d = 150 mm
# case pair (with and without the mat) on it for DROPS drops, one thread each, the two at once.
#   SEEDS="12" DROPS=5 bash scripts/scatter-drop.sh      # the defaults
# Samples and results go to out/scatter/ (sample_<seed>.h5, with_<seed>.h5, without_<seed>.h5,
# and each run's printed lines in .out/.err); the /drops/ of each run are printed at the end.
# A seed whose sample ends outside the void ratio band is reported (the generation warns) and
# its cases still run. Runs on scratch copies beside the examples (hidden files, removed on exit).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${SEEDS:-12}
drops=${DROPS:-5}
bash scripts/setup.sh
cargo build --release --locked --bin impact
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target=$(pwd)/$target ;; esac
bin=$target/release/impact
out=$(pwd)/out/scatter
mkdir -p "$out"
paper=examples/paper
copies=()
trap 'rm -f "${copies[@]}"' EXIT
for seed in $seeds; do
  sample="$out/sample_$seed.h5"
  make="$paper/.scatter_make_$seed.impact"
  drop="$paper/.scatter_full_drop_$seed.impact"
  copies+=("$make" "$drop")
  sed -e "s/^set seed 11$/set seed $seed/" -e "s|sample save \"paper_sample.h5\"|sample save \"$sample\"|" \
    "$paper/make_sample.impact" > "$make"
  sed -e "s|\"paper_sample.h5\"|\"$sample\"|g" "$paper/full_drop.impact" > "$drop"
  grep -q "set seed $seed" "$make" && grep -q "$sample" "$drop" \
    || { echo "scatter-drop: make_sample.impact or full_drop.impact changed; update this script" >&2; exit 1; }
  for case in with_mat without_mat; do
    c="$paper/.scatter_${case}_$seed.impact"
    copies+=("$c")
    sed -e "s/^n_drops = 15$/n_drops = $drops/" -e "s|include \"full_drop.impact\"|include \"$(basename "$drop")\"|" \
      "$paper/${case}_h150.impact" > "$c"
    grep -q "n_drops = $drops" "$c" || { echo "scatter-drop: ${case}_h150.impact changed; update this script" >&2; exit 1; }
  done
  echo "scatter-drop: seed $seed: making the sample ($(date +%T))"
  (cd "$paper" && "$bin" run "$(basename "$make")" -o "$out/make_$seed.h5" --threads 2 > "$out/make_$seed.out" 2> "$out/make_$seed.err")
  grep "^sample:" "$out/make_$seed.out" || true
  echo "scatter-drop: seed $seed: $drops drops with and without the mat ($(date +%T))"
  for case in with_mat without_mat; do
    name=${case%_mat}_$seed
    (cd "$paper" && "$bin" run ".scatter_${case}_$seed.impact" -o "$out/$name.h5" --threads 1 > "$out/$name.out" 2> "$out/$name.err") &
  done
  wait
done
for seed in $seeds; do
  for name in with_$seed without_$seed; do
    echo "== $name"
    # One line a quantity: its name, then its value at each drop.
    "$bin" dump "$out/$name.h5" | awk -v keep='^/drops/(settlement|circumference_change|peak_impact_force|max_contact_force|n_contacts|coordination_number) shape' '
      /^\// { if (line != "") print line; line = ""; if ($0 ~ keep) line = $1 }
      /^  / { if (line != "") line = line " " $1 }
      END { if (line != "") print line }'
  done
done
