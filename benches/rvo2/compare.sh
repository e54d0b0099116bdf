#!/usr/bin/env bash
# Times RVO2 (the C++ reference, built here from a checkout of https://github.com/snape/RVO2)
# beside our world step on the same crowd, alternating the programs config by config so that
# their ratio holds on a noisy machine, and prints the table of docs/performance.md, section
# "Beside RVO2".
#
#   benches/rvo2/compare.sh RVO2_CHECKOUT [REPEATS] [SIZES]
#
# RVO2 is built with g++ -O3 -march=native and OpenMP (its doStep's loops are OpenMP loops; the
# thread count is OMP_NUM_THREADS); ours is the workspace's release profile. Both time steps 6 to
# 10 of vrvo_sim::crowd(n, 1): RVO2 by harness.cc, ours by the example profile_step, whose step is
# the whole World::step (neighbour search, planning, motion and the continuous safety monitor).
# Each cell is the least and the median over REPEATS (default 5) runs, in µs per agent-step; the
# ratios are of the least. "Monitor off" is our ORCA step without the continuous safety monitor
# (vrvo_sim::WorldConfig::monitor), which RVO2 does not have.
set -euo pipefail
rvo2=${1:?usage: benches/rvo2/compare.sh RVO2_CHECKOUT [REPEATS] [SIZES]}
repeats=${2:-5}
sizes=${3:-1000 10000 100000}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

g++ -O3 -march=native -fopenmp -I"$rvo2/src" "$here/harness.cc" "$rvo2"/src/*.cc -o "$work/rvo2"
(cd "$root" && cargo build --release -q -p vrvo-benches --example profile_step)
ours="$root/target/release/examples/profile_step"

for n in $sizes; do
    for threads in 1 2; do
        for _ in $(seq "$repeats"); do
            OMP_NUM_THREADS=$threads "$work/rvo2" "$n" | sed "s/^rvo2 [0-9]* /rvo2 $n $threads /"
            for planner in orca vrvo; do
                "$ours" "$n" 5 "$planner" "$threads" |
                    sed -E "s/^.*: ([0-9.]+) µs per agent-step.*/$planner $n $threads \1/"
            done
            "$ours" "$n" 5 orca "$threads" unmonitored |
                sed -E "s/^.*: ([0-9.]+) µs per agent-step.*/orca-unmonitored $n $threads \1/"
        done
    done
done >"$work/times"

python3 - "$work/times" <<'PY'
import statistics, sys
times = {}
for line in open(sys.argv[1]):
    who, n, threads, us = line.split()
    times.setdefault((int(n), int(threads)), {}).setdefault(who, []).append(float(us))
def cell(v):
    return f"{min(v):.2f} ({statistics.median(v):.2f})"
print("| agents | threads | RVO2 | our ORCA | ORCA / RVO2 | our ORCA, monitor off | off / RVO2 | our V-RVO | V-RVO / RVO2 |")
print("|---|---|---|---|---|---|---|---|---|")
for (n, threads), t in sorted(times.items()):
    r, o, u, v = t["rvo2"], t["orca"], t["orca-unmonitored"], t["vrvo"]
    ratio = lambda x: f"{min(x) / min(r):.2f}"
    print(f"| {n:,} | {threads} | {cell(r)} | {cell(o)} | {ratio(o)} | {cell(u)} | {ratio(u)} | {cell(v)} | {ratio(v)} |")
PY
