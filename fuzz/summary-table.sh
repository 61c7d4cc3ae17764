#!/usr/bin/env bash
# Renders the fuzz runs of fuzz/logs/summary.md as the markdown table of docs/reliability.md.
#
#   fuzz/summary-table.sh [--into FILE] [COMMIT ...]
#
# One row per run written by run-all.sh (the lines that name the commit fuzzed), only those
# whose commit starts with one of COMMIT when given (e.g. `be178ed 1a2b3c4` for one session's
# runs). The libFuzzer rate is `stat::average_exec_per_sec` from logs/TARGET.log when that log
# is of the same run, else executions / fuzzing seconds. The load average is the mean (and
# range) of the 1-minute load average over the samples in logs/loadavg.log (written by
# sample-load.sh: one a minute, with the targets running) taken while the target ran; `-`
# without samples. With `--into FILE` (e.g. docs/reliability.md) the table replaces the lines
# between `<!-- summary-table begin -->` and `<!-- summary-table end -->` in FILE instead of
# going to the standard output.
set -euo pipefail
if [ "${1:-}" = --into ]; then
    into=$(realpath "$2")
    shift 2
    grep -qx '<!-- summary-table begin -->' "$into" && grep -qx '<!-- summary-table end -->' "$into" ||
        { echo "$into has no <!-- summary-table begin --> ... <!-- summary-table end --> lines" >&2; exit 2; }
    table=$(mktemp)
    "$0" "$@" >"$table"
    awk -v table="$table" '
        $0 == "<!-- summary-table begin -->" { print; while ((getline l < table) > 0) print l; skip = 1; next }
        $0 == "<!-- summary-table end -->" { skip = 0 }
        !skip { print }
    ' "$into" >"$into.tmp"
    mv "$into.tmp" "$into"
    rm -f "$table"
    exit 0
fi
cd "$(dirname "$0")"
summary=logs/summary.md
loads=logs/loadavg.log
[ -f "$summary" ] || { echo "no $summary: run fuzz/run-all.sh first" >&2; exit 2; }
[ -f "$loads" ] || loads=/dev/null

echo '| target | executions | wall s | fuzzing s | libFuzzer rate (exec/s) | corpus | peak RSS | crashes | load average (1 min: mean, range) | commit | verdict |'
echo '|---|---|---|---|---|---|---|---|---|---|---|'
awk -F'|' -v commits="$*" -v loads="$loads" '
function trim(s) { gsub(/^ +| +$/, "", s); return s }
function commas(n,   s, out) {
    # 1234567 -> 1,234,567
    s = n ""
    out = ""
    while (length(s) > 3) { out = "," substr(s, length(s) - 2) out; s = substr(s, 1, length(s) - 3) }
    return s out
}
BEGIN {
    n = split(commits, want, " ")
    while ((getline line < loads) > 0) {
        split(line, f, " ")
        k = split(f[5], running, ",")
        for (i = 1; i <= k; i++) {
            t = running[i]
            cnt[t]++; sum[t] += f[2]
            if (!(t in lo) || f[2] < lo[t]) lo[t] = f[2]
            if (!(t in hi) || f[2] > hi[t]) hi[t] = f[2]
        }
    }
}
# The lines of run-all.sh since it names the commit: 10 fields between the bars.
NF == 12 && $4 ~ / s $/ {
    target = trim($2); execs = trim($3); fuzz = trim($4); wall = trim($5)
    commit = trim($7); corpus = trim($8); rss = trim($9); found = trim($10); verdict = trim($11)
    if (n > 0) {
        keep = 0
        for (i = 1; i <= n; i++) if (index(commit, want[i]) == 1) keep = 1
        if (!keep) next
    }
    sub(/ s$/, "", fuzz); sub(/ s$/, "", wall)
    rate = "?"
    log_file = "logs/" target ".log"
    logged_execs = ""; logged_rate = ""
    while ((getline line < log_file) > 0) {
        if (line ~ /stat::number_of_executed_units:/) { logged_execs = line; sub(/.*: */, "", logged_execs) }
        if (line ~ /stat::average_exec_per_sec:/) { logged_rate = line; sub(/.*: */, "", logged_rate) }
    }
    close(log_file)
    if (logged_execs == execs && logged_rate != "") rate = logged_rate
    else if (fuzz + 0 > 0) rate = int(execs / fuzz + 0.5)
    load = "-"
    if (cnt[target] > 0) load = sprintf("%.1f (%.1f to %.1f)", sum[target] / cnt[target], lo[target], hi[target])
    crashes = (found == "0") ? "none" : found
    printf "| `%s` | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", target, \
        (execs ~ /^[0-9]+$/ ? commas(execs) : execs), wall, fuzz, \
        (rate ~ /^[0-9]+$/ ? commas(rate) : rate), corpus, rss, crashes, load, commit, verdict
}
' "$summary"
