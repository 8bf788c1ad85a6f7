#!/bin/bash
# In an AddressSanitizer build, the peabody executable loads its image module
# with dlopen and so reaches the module's thread-local storage through
# __tls_get_addr. GCC 12's runtime guesses such a block's range from a header
# glibc stopped writing in 2.25, and LeakSanitizer then scanned a bogus range
# at exit and crashed ("Tracer caught signal 11"); the executable turns the
# interception off (apps/peabody/sanitizer/asan_default_options.cpp). This runs
# an image command with the runtime's verbose log and fails if the runtime
# still guessed a range, if the tracer crashed, or if the command failed.
#
#   dynamic_tls_test.sh PEABODY GOLDEN_DIR
set -u
peabody=${1:?usage: dynamic_tls_test.sh PEABODY GOLDEN_DIR}
golden=${2:?usage: dynamic_tls_test.sh PEABODY GOLDEN_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

ASAN_OPTIONS="verbosity=2:detect_leaks=1:${ASAN_OPTIONS:-}" \
  "$peabody" golden check --dir "$golden" --report "$work/report" >"$work/log" 2>&1
status=$?
failed=0
if grep -q "suspected; tls=" "$work/log"; then
  echo "FAIL: the sanitizer runtime guessed a dynamic TLS range from a pre-2.25 glibc header:"
  grep "suspected; tls=" "$work/log"
  failed=1
fi
if grep -q "Tracer caught signal" "$work/log"; then
  echo "FAIL: LeakSanitizer's tracer crashed:"
  grep -A1 "Tracer caught signal" "$work/log"
  failed=1
fi
if [ "$status" -ne 0 ]; then
  echo "FAIL: peabody golden check exited $status; its output without the runtime's log:"
  grep -v "^==[0-9]*==" "$work/log" | grep -v "^||" | tail -20
  failed=1
fi
[ "$failed" -eq 0 ] && echo "ok: golden check exit 0, no guessed TLS range, no tracer crash"
exit "$failed"
