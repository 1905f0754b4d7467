#!/usr/bin/env bash
# Mutation testing of the simulation core with cargo-mutants: how many
# deliberately broken versions of the code the sim crate's tests catch.
# Slow (4-60 s per mutant on a 2-core machine; about 850 mutants in the five
# files below), so it is not part of CI. Configuration and reasoned
# exclusions: .cargo/mutants.toml. Results: docs/TESTING.md.
#
#   scripts/mutants.sh                 # the six core files
#   scripts/mutants.sh world/field device/plant   # some of them (paths under crates/sim/src)
#   MUTANTS_OUT=dir MUTANTS_JOBS=2 scripts/mutants.sh ...
set -euo pipefail
cd "$(dirname "$0")/.."

command -v cargo-mutants >/dev/null 2>&1 || cargo install --locked cargo-mutants

files=("$@")
[ ${#files[@]} -gt 0 ] || files=(control/controller world/field device/kinematics device/pneumatics device/plant control/velocity_filter)
out="${MUTANTS_OUT:-target/mutants}"
mkdir -p "$out"
args=()
for f in "${files[@]}"; do args+=(--file "crates/sim/src/${f%.rs}.rs"); done
# One invocation for all files: one baseline build. Extra cargo-mutants
# options (e.g. --in-place in a scratch worktree whose target is warm, or
# --re to rerun some mutants) go in MUTANTS_ARGS (--in-place excludes --jobs).
[ -z "${MUTANTS_JOBS:-}" ] || args+=(--jobs "$MUTANTS_JOBS")
# shellcheck disable=SC2086
cargo mutants --package compliance-sim "${args[@]}" --output "$out" ${MUTANTS_ARGS:-} || true
python3 scripts/mutants-summary.py "$out/mutants.out/outcomes.json"
