#!/usr/bin/env bash
# The scatter between packings (docs/validation.md, "Three packings"): for each seed, the
# paper sample of examples/paper/make_sample.impact made with that seed, then the h_d = 150 mm
# case pair (with and without the mat) on it for DROPS drops, one thread each, the two at once.
#   SEEDS="12" DROPS=5 bash scripts/scatter-drop.sh      # the defaults
#   SEEDS="11" SPHERES=20 bash scripts/scatter-drop.sh    # grains of 20 spheres (docs/validation.md)
#   SEEDS="13" DEPOSIT_DAMPING=0.7 bash scripts/scatter-drop.sh   # a gentler deposit (docs/grains.md)
# Samples and results go to out/scatter/ (sample_<tag>.h5, with_<tag>.h5, without_<tag>.h5,
# and each run's printed lines in .out/.err; the tag is the seed, then _s<SPHERES> and
# _dd<DEPOSIT_DAMPING> when they are set); the /drops/ of each run are printed at the end.
# A seed whose sample ends outside the void ratio band is reported (the generation warns) and
# its cases still run. Runs on scratch copies beside the examples (hidden files, removed on exit).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${SEEDS:-12}
drops=${DROPS:-5}
spheres=${SPHERES:-10}
deposit=${DEPOSIT_DAMPING:-}
bash scripts/setup.sh
# The profile of scripts/run-example.sh (fat LTO, one codegen unit: about 0.9x the time of
# `release`, same results bit for bit); PROFILE=release builds faster.
profile=${PROFILE:-perf}
cargo build --profile "$profile" --locked --bin impact
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target=$(pwd)/$target ;; esac
bin=$target/$profile/impact
out=$(pwd)/out/scatter
mkdir -p "$out"
paper=examples/paper
copies=()
trap 'rm -f "${copies[@]}"' EXIT
tags=()
for seed in $seeds; do
  tag=$seed
  [ "$spheres" = 10 ] || tag=${tag}_s$spheres
  [ -z "$deposit" ] || tag=${tag}_dd$deposit
  tags+=("$tag")
  sample="$out/sample_$tag.h5"
  make="$paper/.scatter_make_$tag.impact"
  drop="$paper/.scatter_full_drop_$tag.impact"
  copies+=("$make" "$drop")
  extra=""
  [ -z "$deposit" ] || extra="deposit_damping $deposit "
  sed -e "s/^set seed 11$/set seed $seed/" -e "s|sample save \"paper_sample.h5\"|sample save \"$sample\"|" \
    -e "s/ spheres 10 fill_volume 1 material ballast / spheres $spheres fill_volume 1 material ballast $extra/" \
    "$paper/make_sample.impact" > "$make"
  sed -e "s|\"paper_sample.h5\"|\"$sample\"|g" "$paper/full_drop.impact" > "$drop"
  grep -q "set seed $seed" "$make" && grep -q "$sample" "$drop" && grep -q " spheres $spheres fill_volume 1 material ballast $extra" "$make" \
    || { echo "scatter-drop: make_sample.impact or full_drop.impact changed; update this script" >&2; exit 1; }
  for case in with_mat without_mat; do
    c="$paper/.scatter_${case}_$tag.impact"
    copies+=("$c")
    sed -e "s|include \"full_drop.impact\"|include \"$(basename "$drop")\"|" "$paper/${case}_h150.impact" > "$c"
    grep -q "include \"$(basename "$drop")\"" "$c" || { echo "scatter-drop: ${case}_h150.impact changed; update this script" >&2; exit 1; }
  done
  echo "scatter-drop: $tag: making the sample ($(date +%T))"
  (cd "$paper" && "$bin" run "$(basename "$make")" -o "$out/make_$tag.h5" --threads 2 > "$out/make_$tag.out" 2> "$out/make_$tag.err")
  grep "^sample:" "$out/make_$tag.out" || true
  echo "scatter-drop: $tag: $drops drops with and without the mat ($(date +%T))"
  for case in with_mat without_mat; do
    name=${case%_mat}_$tag
    (cd "$paper" && "$bin" run ".scatter_${case}_$tag.impact" -o "$out/$name.h5" --threads 1 --set n_drops="$drops" > "$out/$name.out" 2> "$out/$name.err") &
  done
  wait
done
for tag in "${tags[@]}"; do
  for name in with_$tag without_$tag; do
    echo "== $name"
    # One line a quantity: its name, then its value at each drop.
    "$bin" dump "$out/$name.h5" | awk -v keep="^/drops/(settlement|circumference_change|peak_impact_force|pulse_width|max_contact_force|n_contacts|coordination_number) shape" '
      /^\// { if (line != "") print line; line = ""; if ($0 ~ keep) line = $1 }
      /^  / { if (line != "") line = line " " $1 }
      END { if (line != "") print line }'
  done
done
