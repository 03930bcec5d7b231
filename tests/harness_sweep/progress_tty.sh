#!/bin/sh
# Progress (done/total, trials/s, ETA) reaches a terminal: `script` (bsdutils, essential in
# Debian) gives the sweep a pseudo-terminal. Usage: progress_tty.sh WABENCH CONFIG OUT
rm -rf "$3"
script -qec "'$1' sweep '$2' --out '$3' --trials 1 --quiet" /dev/null | tr '\r' '\n' |
  grep -E '^[0-9]+/[0-9]+ trials, [0-9.]+ trials/s, ETA [0-9]+ s'
