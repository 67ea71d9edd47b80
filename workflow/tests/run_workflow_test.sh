#!/usr/bin/env bash
# The corpus workflow on a tiny corpus: 3 simulated sessions (artimate example) of 2 speakers,
# run with --cores 2; then a rerun that must do nothing, and one after a session's
# configuration changed that must redo only that session.
# Usage: run_workflow_test.sh ARTIMATE SNAKEFILE WORKDIR
set -euo pipefail
artimate=$1 snakefile=$2 work=$3
rm -rf "$work" && mkdir -p "$work/corpus/spk1" "$work/corpus/spk2"
i=0
for s in spk1/s1 spk1/s2 spk2/s1; do
  i=$((i + 1))
  "$artimate" example "$work/corpus/$s" --tongue-vertices 800 --sentence "A tip." --seed $i > /dev/null
done
run() { snakemake -s "$snakefile" --directory "$work" --cores 2 --config corpus="$work/corpus" out="$work/out" \
          artimate="$artimate" audit_frames="0-40:10" "$@"; }
run --quiet > "$work/first.log" 2>&1 || { cat "$work/first.log"; exit 1; }
test -s "$work/out/corpus.csv" && test -s "$work/out/corpus.html"
rows=$(($(wc -l < "$work/out/corpus.csv") - 1))
[ "$rows" -eq 3 ] || { echo "corpus.csv has $rows rows, expected 3"; cat "$work/out/corpus.csv"; exit 1; }
grep -q "^spk1__s1,spk1," "$work/out/corpus.csv" || { echo "session/speaker columns wrong"; cat "$work/out/corpus.csv"; exit 1; }
# Nothing changed: nothing to do.
run --dry-run > "$work/second.log" 2>&1
grep -q "Nothing to be done" "$work/second.log" || { echo "a rerun would redo work:"; cat "$work/second.log"; exit 1; }
# One session's configuration changed: only it is compiled again.
echo "# edited" >> "$work/corpus/spk2/s1/artimate.toml"
run --dry-run > "$work/third.log" 2>&1
redo=$(grep -o "wildcards: id=[^ ]*" "$work/third.log" | sort -u | tr '\n' ' ')
[ "$redo" = "wildcards: id=spk2__s1 " ] || {
  echo "the rerun after an edit is not limited to the edited session: $redo"; cat "$work/third.log"; exit 1; }
echo "workflow test passed"
