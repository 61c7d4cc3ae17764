#!/usr/bin/env bash
# Samples the load average and the fuzz targets running, once a minute, into
# fuzz/logs/loadavg.log (time, 1/5/15-minute load averages, the targets running), for the load
# column of fuzz/summary-table.sh. Start it next to run-all.sh (`nohup fuzz/sample-load.sh &`);
# it ends by itself when no fuzz target has run for 10 minutes, or at 02:00 UTC.
cd "$(dirname "$0")"
mkdir -p logs
idle=0
while [ "$(date -u +%H)" != 02 ]; do
    running=$(ps -eo args= | grep -oE -- '-artifact_prefix=artifacts/[a-z_0-9]+/' |
        sed 's|.*artifacts/||; s|/$||' | sort -u | paste -sd, -)
    read -r l1 l5 l15 _ </proc/loadavg
    echo "$(date -u +%FT%T) $l1 $l5 $l15 ${running:--}" >>logs/loadavg.log
    if [ -z "$running" ]; then idle=$((idle + 1)); else idle=0; fi
    [ $idle -ge 10 ] && break
    sleep 60
done
