#!/usr/bin/env bash
# Two builds of impact timed in turn on one case, RUNS runs each at THREADS threads, and each
# one's fastest and median wall time with their ratios (new / old). This host's speed swings
# by up to 1.65x from one minute to the next (ARCHITECTURE.md, "The pair kernel and the speed
# of the DEM stages"), so one run of each compares badly; alternated runs, read by their
# fastest and median, do not. The two runs' results are also compared dataset by dataset
# (bit for bit with h5py when it is installed, else as `impact dump` prints them).
#   bash scripts/bench-ab.sh OLD_BINARY NEW_BINARY [drop1|rest|bonded|fragments|SCRIPT]
#   RUNS=8 THREADS=2 bash scripts/bench-ab.sh /tmp/impact_old target/perf/impact drop1
# Cases: drop1 (default) is examples/paper/with_mat_h150.impact with one 15 ms drop and
# full_drop.impact's three settling solves cut to 4,000 steps (about 10 s; a timing case, not
# a physics one: after so short a settling the hammer leaves the plate from 3 to 11 ms after
# the first peak, which it never does in the paper cases); rest is 30,000
# steps of the bundled paper sample at rest at the paper's stiffness in its mould (about 12 s);
# bonded is 2,100 steps of the same grains as bonded clusters (Table 2's bonds, 15,877 of them;
# about 12-15 s on one thread); fragments is 2,000 steps of them as the paper cases' bonded
# grains, 5 rigid fragments each at a tenth of Table 2's strength (13,484 bonds; about 10 s);
# any other argument is a script path. Scratch copies are made beside the examples (hidden
# files, removed on exit); results go to out/bench-ab/.
set -euo pipefail
cd "$(dirname "$0")/.."
old=$(realpath "$1")
new=$(realpath "$2")
case_name=${3:-drop1}
runs=${RUNS:-8}
threads=${THREADS:-2}
out=$(pwd)/out/bench-ab
mkdir -p "$out"
paper=examples/paper
copies=()
trap 'rm -f "${copies[@]}"' EXIT
# The bundled paper sample in its mould at the paper's stiffness: FILE, local damping, step
# safety, steps, a `bond property` line (empty: rigid clumps; else bonded) and the words after
# `kind bonded bond ballast_bond` (empty: clusters of free spheres; `fragments N`). Three
# records at the end give the bit-for-bit comparison below something to compare.
mould_case() {
  local file=$1 damping=$2 safety=$3 steps=$4 bond=$5 kind=""
  [ -n "$bond" ] && kind=" kind bonded bond ballast_bond${6:+ $6}"
  {
    echo "set seed 11"
    echo "material ballast density 2700 kg/m^3 kn 0.52e8 N/m ks 0.26e8 N/m friction 0.85 damping $damping rolling_friction 0.1 rolling_damping 0.3"
    echo "gravity (0, 0, -9.81) m/s^2"
    [ -n "$bond" ] && echo "$bond"
    echo "sample load \"paper_sample.h5\" material ballast$kind"
    echo "wall plane origin (0, 0, 0) normal (0, 0, 1) material ballast name floor"
    echo "wall cylinder base (0, 0, 0) radius 147 mm material ballast"
    echo "timestep auto safety $safety"
    echo "cycle $steps"
    echo "record ratio mech.ratio"
    echo "record bond_energy energy.bond"
    echo "record kinetic energy.kinetic"
  } > "$file"
}
case "$case_name" in
  drop1)
    fd=$paper/.ab_full_drop.impact
    script=$paper/.ab_drop1.impact
    copies+=("$fd" "$script")
    sed 's/max_steps 20000/max_steps 4000/g' $paper/full_drop.impact > "$fd"
    grep -q "max_steps 4000" "$fd" || { echo "bench-ab: full_drop.impact changed; update this script" >&2; exit 1; }
    # sed, not --set: the OLD build may predate `param`'s --set (it must still read `param`).
    sed -e 's/^param n_drops = .*/param n_drops = 1/' -e 's/^param max_drop_time = .*/param max_drop_time = 15 ms/' \
        -e 's/include "full_drop.impact"/include ".ab_full_drop.impact"/' $paper/with_mat_h150.impact > "$script"
    grep -q '.ab_full_drop.impact' "$script" && grep -q '^param n_drops = 1$' "$script" \
      || { echo "bench-ab: with_mat_h150.impact changed; update this script" >&2; exit 1; }
    ;;
  rest)
    script=$paper/.ab_rest.impact
    copies+=("$script")
    mould_case "$script" 0.3 0.75 30000 ""
    ;;
  bonded)
    script=$paper/.ab_bonded.impact
    copies+=("$script")
    mould_case "$script" 0.7 0.8 2100 "bond property ballast_bond kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 842e3 kPa cohesion 842e3 kPa multiplier 0.5"
    ;;
  fragments)
    script=$paper/.ab_fragments.impact
    copies+=("$script")
    mould_case "$script" 0.7 0.8 2000 "bond property ballast_bond kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 84.2e3 kPa cohesion 84.2e3 kPa multiplier 0.5" "fragments 5"
    ;;
  *) script=$case_name ;;
esac
echo "bench-ab: $script, $runs runs each at $threads thread(s) in turn, $(nproc) core(s)"
declare -A times
for r in $(seq "$runs"); do
  for side in old new; do
    bin=${!side}
    start=$(date +%s.%N)
    "$bin" run "$script" -o "$out/$side.h5" --threads "$threads" > "$out/$side.out" 2> "$out/$side.err"
    end=$(date +%s.%N)
    t=$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')
    times[$side]="${times[$side]:-} $t"
    printf 'bench-ab: run %d %s %.2f s\n' "$r" "$side" "$t"
  done
done
stats() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {m = (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2; printf "%.3f %.3f", a[1], m}'; }
read -r old_min old_med <<< "$(echo "${times[old]}" | stats)"
read -r new_min new_med <<< "$(echo "${times[new]}" | stats)"
echo "bench-ab: old fastest $old_min s, median $old_med s"
echo "bench-ab: new fastest $new_min s, median $new_med s"
awk -v a="$old_min" -v b="$new_min" -v c="$old_med" -v d="$new_med" \
  'BEGIN {printf "bench-ab: new / old: fastest %.3f, median %.3f\n", b / a, d / c}'
# Bit for bit when h5py is at hand, else as `impact dump` prints them (6 significant digits).
if python3 -c 'import h5py' 2> /dev/null; then
  python3 - "$out/old.h5" "$out/new.h5" <<'EOF'
import sys, h5py
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
bad = []
def visit(name, o):
    if isinstance(o, h5py.Dataset):
        y = b[name][()] if name in b else None
        x = o[()]
        if y is None or getattr(x, "shape", None) != getattr(y, "shape", None) or bytes(memoryview(x)) != bytes(memoryview(y)):
            bad.append(name)
seen = []
a.visit(lambda name: seen.append(name) if isinstance(a[name], h5py.Dataset) else None)
a.visititems(visit)
if not seen:
    print("bench-ab: the results hold no dataset to compare")
else:
    print(f"bench-ab: the two results are equal bit for bit ({len(seen)} datasets)" if not bad else f"bench-ab: {len(bad)} of {len(seen)} datasets differ, e.g. {bad[0]}")
EOF
elif diff <("$new" dump "$out/old.h5") <("$new" dump "$out/new.h5") > "$out/dump.diff"; then
  echo "bench-ab: the two results are equal (impact dump, 6 digits)"
else
  echo "bench-ab: the two results differ: $out/dump.diff ($(wc -l < "$out/dump.diff") lines)"
fi
