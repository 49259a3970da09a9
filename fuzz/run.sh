#!/usr/bin/env bash
# Fuzzes the glTF loader, the YAML config parser and the .vdb volume reader
# with libFuzzer (clang, ASan + UBSan, assertions on). Configures and builds
# build-fuzz, makes the seed corpora in a temp folder (the project's generated
# scenes and configs, the YAML examples of docs/config.md, .vdb files written
# with OpenVDB, and ../shared/scenes when present), runs the fuzzers for
# SECONDS in all, split evenly among them, and prints how many inputs each ran.
# A crash, sanitizer report, leak, timeout or out-of-memory stops with exit 1
# and leaves the input in build-fuzz/findings/ (reproduce: build-fuzz/fuzz/NAME FILE).
#   fuzz/run.sh [SECONDS] [gltf_fuzzer|config_fuzzer|vdb_fuzzer ...]     SECONDS default 60 ($FUZZ_SECONDS)
# vdb_fuzzer is among the defaults where the build has OpenVDB.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VPLPOOL_FUZZ_BUILD_DIR:-$root/build-fuzz}"
scenes="${VPLPOOL_SCENES:-$root/../shared/scenes}"
seconds="${1:-${FUZZ_SECONDS:-60}}"
shift $(($# > 0 ? 1 : 0))
fuzzers=("$@")

"$root/vplpool" deps fuzz  # clang, libFuzzer and the libraries, when missing
if [[ ! -f "$build/build.ninja" ]]; then
  mkdir -p "$build"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=Sanitize -DVPLPOOL_FUZZ=ON -DBUILD_TESTING=OFF \
    >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
fi
if ((${#fuzzers[@]} == 0)); then
  fuzzers=(gltf_fuzzer config_fuzzer)
  # grep without -q reads all of it: cmake, cut short, would fail the pipe (pipefail).
  cmake --build "$build" --target help | grep '^vdb_fuzzer:' >/dev/null && fuzzers+=(vdb_fuzzer)
fi
# The time is the run's, not each fuzzer's: a fuzzer added to the list does not lengthen CI.
per_fuzzer=$((seconds / ${#fuzzers[@]}))
((per_fuzzer >= 1)) || per_fuzzer=1
if ! cmake --build "$build" --target "${fuzzers[@]}" fuzz_seeds >"$build/build.log" 2>&1; then
  tail -n 60 "$build/build.log" >&2
  echo "fuzz: build failed; full log in $build/build.log" >&2
  exit 1
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/vplpool-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/gltf" "$work/config" "$work/vdb" "$work/cwd" "$build/findings"

# glTF seeds: generated scenes, a plain GLB, shared scenes (external files embedded).
shared=()
[[ -d "$scenes" ]] && mapfile -t shared < <(find "$scenes" -name '*.glb' -o -name '*.gltf' | sort)
"$build/fuzz/fuzz_seeds" "$work/gltf" --max-bytes 262144 "${shared[@]}" >&2
# Config seeds: the shipped configs and every YAML example of the user reference.
cp "$root"/configs/*.yaml "$work/config/"
# And the configs that crashed, hung or misled a release (fuzz/seeds/config/, each says which).
cp "$root"/fuzz/seeds/config/*.yaml "$work/config/"
awk -v out="$work/config/doc_" '/^```yaml$/ { n++; on = 1; next } /^```$/ { on = 0 } on { print > (out n ".yaml") }' \
  "$root/docs/config.md"
# And the shipped configs under command-line overrides (config_fuzzer.cpp reads a
# first line "# overrides: ..."), among them the combinations issue 16 found.
i=0
for o in "--mode pooled" "--mode rsm --vpls 1" "--vpls 16 --mode pooled" "--vpls 4097" "--turntable 3 --frames 1-2" \
         "--resolution 8x8 --seed 7 --frames 0" "--mode allsm --vpls 2" "--interleave 9" "--interleave 3 --vpls 5" \
         "--near-field-rays 65"; do
  for c in "$root"/configs/*.yaml; do
    { echo "# overrides: $o"; cat "$c"; } >"$work/config/override_$((i++)).yaml"
  done
done

# .vdb seeds: small files written with OpenVDB, the reader's repro cases, and
# shared .vdb files (../shared/scenes/vdb/smoke.vdb is larger than --max-bytes).
if [[ " ${fuzzers[*]} " == *" vdb_fuzzer "* ]]; then
  shared=()
  [[ -d "$scenes" ]] && mapfile -t shared < <(find "$scenes" -name '*.vdb' | sort)
  "$build/fuzz/fuzz_seeds" --vdb "$work/vdb" --max-bytes 262144 "${shared[@]}" >&2
fi

# Leaks are findings too. Allocations above 1 GiB count as out-of-memory: no
# input of this size should make the loader ask for that much.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
status=0
for f in "${fuzzers[@]}"; do
  corpus="$work/${f%_fuzzer}"
  log="$build/findings/$f.log"
  echo "fuzz: $f for ${per_fuzzer} s, $(ls "$corpus" | wc -l) seeds" >&2
  rc=0
  # OpenVDB's own leaks on its exception paths (fuzz/lsan_openvdb.supp says which) are not findings.
  lsan="${LSAN_OPTIONS:-}"
  [[ "$f" == vdb_fuzzer ]] && lsan="suppressions=$root/fuzz/lsan_openvdb.supp${lsan:+:$lsan}"
  (cd "$work/cwd" && LSAN_OPTIONS="$lsan" "$build/fuzz/$f" -max_total_time="$per_fuzzer" -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=1024 -dict="$root/fuzz/${f%_fuzzer}.dict" -print_final_stats=1 \
    -artifact_prefix="$build/findings/$f-" "$corpus") >"$log" 2>&1 || rc=$?
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)"
  echo "fuzz: $f ran ${runs:-?} inputs in ${per_fuzzer} s (exit $rc); log $log" >&2
  if ((rc != 0)); then
    status=1
    grep -m 3 -E "ERROR: |SUMMARY: |runtime error:|Test unit written" "$log" >&2 || tail -n 20 "$log" >&2
  fi
done
exit $status
