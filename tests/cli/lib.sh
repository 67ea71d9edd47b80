# Shared by the CLI test scripts (sourced before they `cd "$work"`): failure, error and
# nothing-written checks. They run in the current folder; out.txt and err.txt are scratch.

fail() { echo "FAIL: $*"; exit 1; }

# expect_error_exit EXIT REGEX CMD...: that exit code, one stderr line matching (usage errors,
# exit 2, add a second line pointing at --help), nothing on stdout.
expect_error_exit() {
  local want="$1" re="$2"; shift 2
  "$@" > out.txt 2> err.txt; local rc=$?
  [ "$rc" -eq "$want" ] || fail "exit $rc, expected $want: $*  (stderr: $(cat err.txt))"
  local lines=1
  [ "$want" -eq 2 ] && lines=2
  [ "$(wc -l < err.txt)" -eq "$lines" ] || fail "expected $lines stderr lines, got: $(cat err.txt)"
  head -1 err.txt | grep -Eq "^artimate: error: .*$re" || fail "stderr '$(cat err.txt)' !~ $re"
  [ ! -s out.txt ] || fail "stdout not empty: $(cat out.txt)"
}

# nothing_written FILE...: none of the files exist, and no temporary file is left.
nothing_written() {
  for f in "$@"; do [ ! -e "$f" ] || fail "$f was written"; done
  ls -a | grep -Eq '\.tmp|tmp\.' && fail "temporary files left: $(ls -a)"
  return 0
}
