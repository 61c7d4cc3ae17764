#!/usr/bin/env bash
# Runs every fuzz target, one after the other, at the lowest CPU priority.
#
#   fuzz/run-all.sh SECONDS [LONG_SECONDS] [TARGET ...]
#
# Each target runs SECONDS (the cloud readers pcd, pcd_header, ply and the model-file decoders
# model_file, model_payload run LONG_SECONDS, default SECONDS) with libFuzzer's limits of
# docs/reliability.md: inputs up to 1 MiB, 10 s per input, 1 GiB of memory. The corpus of a
# target is fuzz/corpus/TARGET (not committed), started from the committed seeds in
# fuzz/seeds/TARGET and, when ../shared/haf exists, from the reference files (read in place by
# gen-corpus, never copied into the repository). Crashes go to fuzz/artifacts/TARGET/, the last
# MiB of each target's output to fuzz/logs/TARGET.log, one summary line per target (with the
# commit fuzzed) to fuzz/logs/summary.md. Every target to run is built once before the first
# runs, so editing the sources while the script runs changes nothing it fuzzes. Exit status 1 when any
# target found a crash, leak, timeout or out-of-memory input.
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`); on a stable toolchain RUSTC_BOOTSTRAP=1 lets
# it pass the sanitizer flags. Regenerate the seeds with
# `cargo run --bin gen-corpus -- seeds` in fuzz/.
set -uo pipefail
cd "$(dirname "$0")"

if [ $# -lt 1 ]; then
    sed -n '2,/^set/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 2
fi
secs=$1
shift
long=$secs
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
    long=$1
    shift
fi
export RUSTC_BOOTSTRAP=1
shared=${TOPOGRASP_SHARED:-../../shared/haf}

if [ $# -gt 0 ]; then
    targets=("$@")
else
    mapfile -t targets < <(cargo fuzz list | grep -vx gen-corpus)
fi

mkdir -p logs corpus
# Every target to run (and gen-corpus) is built now, then run as a binary: `cargo fuzz run` would
# rebuild from whatever the sources are when its turn comes.
nice -n 19 cargo build --quiet --bin gen-corpus || exit 2
if [ $# -gt 0 ]; then
    # Only the targets named (a rebuild of every target takes long on a loaded machine).
    for t in "${targets[@]}"; do
        nice -n 19 cargo fuzz build "$t" || exit 2
    done
else
    nice -n 19 cargo fuzz build || exit 2
fi
bin=target/x86_64-unknown-linux-gnu/release
commit=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- .. || echo +dirty)
if [ -d "$shared" ]; then
    ./target/debug/gen-corpus logs/shared-seeds --shared "$shared"
fi

status=0
for t in "${targets[@]}"; do
    case $t in
        pcd | pcd_header | ply | model_file | model_payload) s=$long ;;
        *) s=$secs ;;
    esac
    mkdir -p "corpus/$t"
    cp -n "seeds/$t"/* "corpus/$t/" 2>/dev/null
    cp -n "logs/shared-seeds/$t"/* "corpus/$t/" 2>/dev/null
    echo "== $t: $s s" >&2
    start=$(date +%s)
    mkdir -p "artifacts/$t"
    # What `cargo fuzz run` would do, without its rebuild; the log keeps the last MiB (the
    # final statistics are at its end).
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_odr_violation=0 \
        nice -n 19 "$bin/$t" -artifact_prefix="artifacts/$t/" \
        -max_total_time="$s" -rss_limit_mb=1024 -timeout=10 -max_len=1048576 \
        -print_final_stats=1 "corpus/$t" 2>&1 | tail -c 1048576 >"logs/$t.log"
    rc=${PIPESTATUS[0]}
    took=$(($(date +%s) - start))
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1)
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1)
    fuzzed=$([ "${rate:-0}" -gt 0 ] && echo $((${execs:-0} / rate)) || echo "?")
    rss=$(grep -o 'stat::peak_rss_mb: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1)
    files=$(find "corpus/$t" -type f | wc -l)
    kib=$(du -sk "corpus/$t" | cut -f1)
    found=$(find "artifacts/$t" -type f 2>/dev/null | wc -l)
    verdict=ok
    if [ "$rc" -ne 0 ]; then
        verdict="FAILED (exit $rc, see logs/$t.log)"
        status=1
    fi
    # target | executions | seconds fuzzing (executions / average rate) | wall seconds | date |
    # commit | corpus | peak RSS | artifacts | verdict
    printf '| %s | %s | %s s | %s s | %s | %s | %s files, %s KiB | %s MB | %s | %s |\n' \
        "$t" "${execs:-?}" "$fuzzed" "$took" "$(date -u +%F)" "$commit" "$files" "$kib" \
        "${rss:-?}" "$found" "$verdict" | tee -a logs/summary.md
    # The scratch folders of finished fuzzer processes.
    for d in /dev/shm/topograsp-fuzz-*; do
        [ -d "$d" ] || continue
        pid=${d##*-}
        kill -0 "$pid" 2>/dev/null || rm -rf "$d"
    done
done
exit $status
