#!/bin/sh
# End to end: `dva optimize` against the SciPy peer (bench/peer), and the
# floor under any dva run on this machine.
#
#   bench/e2e.sh [BUILD_DIR]      RUNS=15 runs of each command, the peer's
#                                 taking turns with dva's (the machine's
#                                 speed drifts over seconds: a ratio is only
#                                 fair within one alternation)
#
# Prints "name value unit" lines (bench/README.md, "End to end"):
#   noop_ms                    a process that loads dva's libraries, no work
#   version_ms                 dva --version
#   optimize_notransient_ms    dva optimize on the peer's problem (the design
#                              problem without the start-up limit, which the
#                              peer does not model)
#   optimize_notransient_spin_ms      the same with libgomp's own default wait
#                              (GOMP_SPINCOUNT=300000; dva's is passive)
#   optimize_design_ms         dva optimize problems/gebai2016-design.cfg
#   first_search_ms            the library's first dva_optimise_run + best
#                              design in a fresh process (dva_bench first,
#                              with dva's passive wait)
#   peer_ms                    scipy_peer.py --optimize 32, the whole process
#                              (left out when python3-scipy is missing)
# and the ratios peer/optimize and peer/(noop + first search): the second is
# the most any dva could reach here, however little it did besides search.
set -eu
cd "$(dirname "$0")/.."
b=${1:-build}
runs=${RUNS:-15}
py=/usr/bin/python3
dva=$b/src/cli/dva
for f in "$b/bench/dva_e2e" "$b/bench/dva_noop" "$b/bench/dva_bench" "$dva"; do
    [ -x "$f" ] || { echo "e2e.sh: $f is missing (ninja -C $b)" >&2; exit 2; }
done
needed() { readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' |
           grep -v '^ld-linux' | sort; }
if [ "$(needed "$dva")" != "$(needed "$b/bench/dva_noop")" ]; then
    echo "e2e.sh: dva_noop does not load what dva loads:" >&2
    needed "$dva" >&2
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
cfg=$tmp/design-notransient.cfg
grep -v 'transient_yield_sf_min' problems/gebai2016-design.cfg > "$cfg"
set --
if "$py" -c 'import numpy, scipy' 2>/dev/null; then
    set -- -- peer "$py" bench/peer/scipy_peer.py --optimize 32
else
    echo "# no peer: $py lacks numpy or scipy (python3-numpy, python3-scipy)"
fi
echo "# $(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$b/bench/dva_e2e" "$runs" \
    noop "$b/bench/dva_noop" -- \
    version "$dva" --version -- \
    optimize_notransient "$dva" optimize "$cfg" --quiet -o "$tmp/a" -- \
    optimize_notransient_spin GOMP_SPINCOUNT=300000 \
        "$dva" optimize "$cfg" --quiet -o "$tmp/b" -- \
    optimize_design "$dva" optimize problems/gebai2016-design.cfg --quiet \
        -o "$tmp/c" "$@" | tee "$tmp/e2e.txt"
i=0
while [ "$i" -lt "$runs" ]; do
    DVA_BENCH=first OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} \
        "$b/bench/dva_bench" |
        sed -n 's/^optimize_design_notransient_first_seconds \([0-9.]*\) s/\1/p'
    i=$((i + 1))
done | sort -n > "$tmp/first.txt"
first=$(awk '{v[NR] = $1 * 1000} END {m = int((NR + 1) / 2);
    printf "%.2f", NR % 2 ? v[m] : (v[m] + v[m + 1]) / 2}' "$tmp/first.txt")
awk -v m="$first" 'NR == 1 {lo = $1}
    END {printf "first_search_ms %s ms (%.2f-%.2f)\n", m, lo * 1e3, $1 * 1e3}' \
    "$tmp/first.txt"
[ $# -gt 0 ] || exit 0
ms() { sed -n "s/^$1_ms \([0-9.]*\) ms.*/\1/p" "$tmp/e2e.txt"; }
awk -v peer="$(ms peer)" -v opt="$(ms optimize_notransient)" \
    -v spin="$(ms optimize_notransient_spin)" -v noop="$(ms noop)" \
    -v first="$first" 'BEGIN {
    printf "peer_over_optimize %.1f x\n", peer / opt
    printf "peer_over_optimize_spin %.1f x\n", peer / spin
    printf "peer_over_floor %.1f x (noop + first search: %.2f ms)\n",
           peer / (noop + first), noop + first }'
