#!/bin/sh
# One vcz stress campaign as N shards on one machine with GNU parallel, merged into the
# campaign.json one run would give (`tests/cluster.rs` runs this script and checks that).
#
#   WORLD=worlds/gusts.toml RUNS=200 SEED=1 N=4 OUT=out/campaign sh deploy/parallel.sh
#
# Shard K runs the episodes i with i mod N == K (`--shard K/N`); each episode depends on
# (seed, i) alone, so the shards together are the campaign.
set -eu
WORLD=${WORLD:-worlds/gusts.toml}
RUNS=${RUNS:-200}
SEED=${SEED:-1}
N=${N:-4}
OUT=${OUT:-out/campaign}
# A shard with a failing episode exits 1, and parallel counts it; `vcz merge` below refuses a
# set that misses episodes, so a shard that did not finish is still caught.
parallel --halt never \
  vcz stress "$WORLD" --runs "$RUNS" --seed "$SEED" --shard "{}/$N" --jobs 1 --quiet \
  --out "$OUT/shard-{}" ::: $(seq 0 $((N - 1))) >/dev/null || true
exec vcz merge $(seq -f "$OUT/shard-%g" 0 $((N - 1))) --out "$OUT/merged"
