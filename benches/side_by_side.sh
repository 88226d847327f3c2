#!/usr/bin/env bash
# Side-by-side timing of this checkout against an earlier commit, in one run on one
# machine (the machines are shared and noisy: only ratios measured together mean
# anything). Builds BASE in a git worktree with its own target directory (reused if
# it is there), then runs each timing example alternately, old and new, and prints
# the wall times, their ratio and the load.
#
#   benches/side_by_side.sh [BASE] [ROUNDS]      # BASE default HEAD~1, ROUNDS default 3
#
# Cases: the seed-004 run-up (500 000 steps, `runup_timing`, first line) and the
# torsional cases of `torsional_timing` (seed 000 with DTC, the 68-DOF chain at two
# steps), and the contact path's microseconds per step (`contact_timing`: one pair,
# the two-stage chain). Takes about (3 s + 50 s + 6 s) x 2 x ROUNDS after the builds.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-HEAD~1}
rounds=${2:-3}
rev=$(git rev-parse --short "$base")
wt=${TMPDIR:-/tmp}/gearflex-base-$rev
if [ ! -d "$wt" ]; then
  git worktree add -f "$wt" "$rev" >/dev/null
fi
echo "building $rev in $wt and this checkout ($(git rev-parse --short HEAD)) ..."
(cd "$wt" && CARGO_TARGET_DIR="$wt/target" cargo build -q --release --example runup_timing --example torsional_timing --example contact_timing)
cargo build -q --release --example runup_timing --example torsional_timing --example contact_timing
old=$wt/target/release/examples
new=target/release/examples
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "load before: $(load)"
runup() { "$1/runup_timing" 2>/dev/null | head -1 | sed -E 's/.* in ([0-9.]+) s.*/\1/' || true; }
torsional() {
  "$1/torsional_timing" 2>/dev/null | awk '
    /seed 000/ { for (i = 1; i <= NF; i++) if ($i == "s" && $(i+1) == "wall") { print "seed000", $(i-1); break } }
    /dt 2e-5 s:/ { print "chain_2e-5", $4 }
    /dt 4e-5 s:/ { print "chain_4e-5", $4 }' || true
}
contact() {
  "$1/contact_timing" 2>/dev/null | awk '
    /^one pair/ { for (i = 1; i <= NF; i++) if ($i == "us/step") { print "contact_1_us", $(i-1); break } }
    /two-stage chain/ { for (i = 1; i <= NF; i++) if ($i == "us/step") { print "contact_2_us", $(i-1); break } }' || true
}
declare -A o n
for r in $(seq "$rounds"); do
  o[runup]+="$(runup "$old") "; n[runup]+="$(runup "$new") "
  while read -r k v; do o[$k]+="$v "; done < <(torsional "$old")
  while read -r k v; do n[$k]+="$v "; done < <(torsional "$new")
  while read -r k v; do o[$k]+="$v "; done < <(contact "$old")
  while read -r k v; do n[$k]+="$v "; done < <(contact "$new")
done
echo "load after: $(load)"
printf '%-12s %-28s %-28s %s\n' case "$rev [s or us]" "HEAD [s or us]" "ratio of medians old/new"
for k in runup seed000 chain_2e-5 chain_4e-5 contact_1_us contact_2_us; do
  med() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
  mo=$(echo "${o[$k]:-}" | med); mn=$(echo "${n[$k]:-}" | med)
  ratio=$(awk -v a="$mo" -v b="$mn" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }')
  printf '%-12s %-28s %-28s %s\n' "$k" "${o[$k]:-}" "${n[$k]:-}" "$ratio"
done
