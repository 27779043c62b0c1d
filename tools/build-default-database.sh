#!/usr/bin/env bash
# Builds the shipped default emission database, database/default.hemi:
#   1. generates the default virtual campaign (tools/virtual-flight-test/specs/default.toml,
#      200 flyovers x 40 microphones, seed fixed in the spec: the same bytes on every run
#      and at any thread count);
#   2. ingests it with hemiprint's default model (`--effects seed`) at a 1.25 s emission
#      step (override with EMISSION_STEP=...): at the ingest default of 0.5 s the database is
#      47 MB, at the seed tool's 1 s 23.6 MB, at 1.25 s under 20 MB, small enough for git;
#      1.25 s is 50-100 m of flight path between hemispheres at 40-80 m/s;
#   3. writes database/default.hemi atomically and prints its size.
# Usage: tools/build-default-database.sh [CAMPAIGN_DIR]   (default: a temporary folder,
# removed at the end; give a folder to keep the campaign).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
keep=""
if [[ $# -ge 1 ]]; then
  campaign="$1"
  keep=1
else
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  campaign="$tmp/campaign"
fi
cargo build --release -p hemiprint -p virtual-flight-test
time ./target/release/virtual-flight-test tools/virtual-flight-test/specs/default.toml --out "$campaign"
mkdir -p database
time ./target/release/hemiprint ingest "$campaign" --out database/default.hemi --effects seed --emission-step "${EMISSION_STEP:-1.25}"
ls -l database/default.hemi
du -h database/default.hemi
if [[ -n "$keep" ]]; then echo "campaign kept in $campaign"; fi
