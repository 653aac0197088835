# Shared by the shell tests (sourced): a temporary folder removed on exit, pass/fail counters,
# `check NAME EXPECTED_RC COMMAND...` (exit code) and `says NAME TEXT` (stderr of the last check).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
check() {  # check NAME EXPECTED_RC COMMAND...
  local name="$1" want="$2"
  shift 2
  "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [ "$rc" -eq "$want" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL $name: exit $rc, expected $want"; cat "$tmp/stderr"; fi
}
says() {  # says NAME TEXT: stderr of the last check contains TEXT
  if grep -qF -- "$2" "$tmp/stderr"; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL $1: stderr lacks '$2'"; cat "$tmp/stderr"; fi
}
