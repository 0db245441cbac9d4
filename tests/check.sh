# Sourced by the shell tests: `check NAME EXPECTED_CODE COMMAND...` runs COMMAND with its
# output in $tmp/out and $tmp/err, prints ok or FAIL (with the output), and sets fail=1 on
# a wrong exit code. The caller sets tmp (a scratch folder) and fail=0 first.
check() {
  local name=$1 want=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL $name: exit $got, expected $want"; cat "$tmp/out" "$tmp/err"; fail=1
  else
    echo "ok   $name"
  fi
}
