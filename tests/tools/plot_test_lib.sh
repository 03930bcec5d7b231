# Shared by plot_*_test.sh (sourced; they set py, script and work first).
fail() { echo "FAIL: $*"; exit 1; }

# check_png FILE: a PNG with axes, curves and labels is far above 10 kB; an empty one is not.
check_png() {
  [ -f "$1" ] || fail "$1 not written"
  size=$(wc -c < "$1")
  [ "$size" -gt 10240 ] || fail "$1 is only $size bytes"
  [ "$(head -c 4 "$1" | tail -c 3)" = "PNG" ] || fail "$1 is not a PNG"
  echo "ok: $1 ($size bytes)"
}

# expect_error NAME SUBSTRING ARGS...: exit code 2 and SUBSTRING in stderr.
expect_error() {
  name=$1 want=$2
  shift 2
  "$py" "$script" "$@" > "$work/$name.out" 2> "$work/$name.err"
  rc=$?
  [ "$rc" -eq 2 ] || fail "$name: exit code $rc, expected 2"
  grep -qF -- "$want" "$work/$name.err" \
    || fail "$name: stderr lacks '$want': $(cat "$work/$name.err")"
  echo "ok: $name: $(cat "$work/$name.err")"
}
