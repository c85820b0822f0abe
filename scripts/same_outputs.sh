#!/usr/bin/env bash
# Behaviour check for a refactoring: run every shipped world and sweep with two builds
# and compare their outputs byte for byte.
#   scripts/same_outputs.sh BASE_BINARY NEW_BINARY [WORK_DIR]
# Worlds: summary.json, trajectory.csv, contacts.csv; sweeps: results.csv,
# thresholds.csv, table.txt (SWEEPS=0 skips the sweeps, which take minutes each).
# Exit 1 on the first difference listed at the end.
set -uo pipefail
base=$1; new=$2; work=${3:-$(mktemp -d)}
cd "$(dirname "$0")/.."
fail=0
mkdir -p "$work/base" "$work/new"
for w in worlds/*.ron; do
    name=$(basename "$w" .ron)
    case "$name" in sweep-*) continue ;; esac
    for b in base new; do
        bin=$base; [ "$b" = new ] && bin=$new
        rm -rf "$work/$b/$name"
        "$bin" run "$w" --quiet --out "$work/$b/$name" >"$work/$b/$name.stdout" 2>&1
        echo $? >"$work/$b/$name.rc"
    done
    for f in summary.json trajectory.csv contacts.csv; do
        if [ -e "$work/base/$name/$f" ] || [ -e "$work/new/$name/$f" ]; then
            cmp -s "$work/base/$name/$f" "$work/new/$name/$f" || { echo "DIFF $name/$f"; fail=1; }
        fi
    done
    cmp -s "$work/base/$name.rc" "$work/new/$name.rc" || { echo "DIFF $name exit code"; fail=1; }
    echo "checked $name"
done
for s in worlds/sweep-*.ron; do
    [ "${SWEEPS:-1}" = 0 ] && break
    name=$(basename "$s" .ron)
    for b in base new; do
        bin=$base; [ "$b" = new ] && bin=$new
        rm -rf "$work/$b/$name"
        "$bin" sweep "$s" --quiet --out "$work/$b/$name" >/dev/null 2>&1
    done
    for f in results.csv thresholds.csv table.txt; do
        cmp -s "$work/base/$name/$f" "$work/new/$name/$f" || { echo "DIFF $name/$f"; fail=1; }
    done
    echo "checked $name"
done
[ $fail = 0 ] && echo "all outputs identical"
exit $fail
