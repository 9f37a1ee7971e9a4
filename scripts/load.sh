#!/usr/bin/env bash
# Load the machine to reproduce timing flakes: N busy loops for S seconds (default 2, 300).
#   bash scripts/load.sh 2 600 &     then loop the suspect test beside it
n=${1:-2}; s=${2:-300}
for _ in $(seq "$n"); do timeout "$s" sh -c 'while :; do :; done' & done
wait
