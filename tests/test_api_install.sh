#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The library as a user meets it: `cmake --install` into a temporary prefix,
# then, outside the source tree, the worked C example built with pkg-config
# and with find_package(auvsim) and run; the exported symbols (only auv_),
# the soname, the header alone, the Python package from the prefix, and the
# prefix moved elsewhere (the .pc and the Python package find the library
# relative to themselves).
#
# usage: test_api_install.sh BUILD_DIR SOURCE_DIR PYTHON [SANITIZERS]
set -euo pipefail
build=$1 src=$2 python=${3:-} san=${4:-}
tmp=$(mktemp -d /tmp/auvsim-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok   $*"; }
cflags=""
[ -n "$san" ] && cflags="-fsanitize=$san -fno-omit-frame-pointer"

prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
lib=$(find "$prefix" -name 'libauvsim.so.*.*.*' -print -quit)
[ -n "$lib" ] || fail "no libauvsim.so.X.Y.Z under $prefix"
libdir=$(dirname "$lib")
for f in "$libdir/libauvsim.so" "$libdir/libauvsim.so.0" "$prefix/include/auvsim.h" \
         "$libdir/pkgconfig/auvsim.pc" "$libdir/cmake/auvsim/auvsimConfig.cmake" \
         "$libdir/cmake/auvsim/auvsimConfigVersion.cmake" "$prefix/bin/auvsim"; do
  [ -e "$f" ] || fail "not installed: ${f#$prefix/}"
done
ok "installed: lib, soname link, header, auvsim.pc, CMake package, the auvsim program"

soname=$(objdump -p "$lib" | awk '/SONAME/ {print $2}')
[ "$soname" = libauvsim.so.0 ] || fail "soname is '$soname', expected libauvsim.so.0"
ok "soname $soname"
exported=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVW]$/ {print $3}' | sed 's/@.*//' | sort -u)
others=$(grep -v -e '^auv_' -e '^AUVSIM_0$' <<<"$exported" || true)
[ -z "$others" ] || fail "exported beyond the API: $(echo $others | head -c 400)"
count=$(grep -c '^auv_' <<<"$exported")
[ "$count" -ge 40 ] || fail "only $count auv_ symbols exported"
for sym in auv_sim_fault auv_sim_faults auv_sim_clear_faults auv_fault_kind_name \
           auv_tape_fault_count auv_tape_fault; do
  grep -qx "$sym" <<<"$exported" || fail "not exported: $sym (api/auvsim.map)"
done
ok "nm -D: $count symbols, every one auv_ (the fault functions among them)"

# The installed header on its own, strict.
printf '#include <auvsim.h>\nint main(void) { return auv_version() == 0; }\n' >"$tmp/alone.c"
cc -std=c17 -Wall -Wextra -Wpedantic -Werror -I"$prefix/include" -c "$tmp/alone.c" -o "$tmp/alone.o" \
  || fail "the installed auvsim.h does not compile alone"
ok "auvsim.h compiles alone (-std=c17 -Wpedantic -Werror)"

check_fly() { # $1 = binary, $2 = how it was built
  "$1" >"$tmp/fly.out" 2>&1 || { cat "$tmp/fly.out"; fail "fly ($2) exited non-zero"; }
  grep -q "targets reached" "$tmp/fly.out" && grep -q "byte-identical" "$tmp/fly.out" \
    || { cat "$tmp/fly.out"; fail "fly ($2): targets or restart"; }
  ok "examples/c/fly.c built with $2 against the installed library: $(grep '^final' "$tmp/fly.out")"
}

# 1. pkg-config, in a directory of its own.
mkdir "$tmp/pc" && cp "$src/examples/c/fly.c" "$tmp/pc/"
export PKG_CONFIG_PATH="$libdir/pkgconfig"
flags=$(pkg-config --cflags --libs auvsim) || fail "pkg-config --cflags --libs auvsim"
(cd "$tmp/pc" && cc -std=c17 -Wall -Wextra -Werror $cflags fly.c $flags -lm \
   -Wl,-rpath,"$libdir" -o fly) || fail "cc fly.c \$(pkg-config --cflags --libs auvsim)"
check_fly "$tmp/pc/fly" "pkg-config ($flags)"

# 2. find_package(auvsim), the example's own CMakeLists.txt.
cmake -S "$src/examples/c" -B "$tmp/cm" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_C_FLAGS="$cflags" >"$tmp/cm.log" 2>&1 || { cat "$tmp/cm.log"; fail "cmake find_package(auvsim)"; }
cmake --build "$tmp/cm" >"$tmp/cmb.log" 2>&1 || { cat "$tmp/cmb.log"; fail "building with find_package"; }
deps=$(ldd "$tmp/cm/fly") # whole, not piped into grep -q (SIGPIPE under pipefail)
grep -q "$libdir/libauvsim.so.0" <<<"$deps" || { echo "$deps"; fail "the CMake build does not use the installed library"; }
check_fly "$tmp/cm/fly" "find_package(auvsim)"

# 3. Python from the prefix (not the build tree).
if [ -n "$python" ]; then
  pydir=$(dirname "$(find "$prefix" -path '*auvsim/__init__.py' -print -quit)")
  [ -d "$pydir" ] || fail "the Python package was not installed"
  where=$(PYTHONPATH=$(dirname "$pydir") "$python" -c \
    'import auvsim; print(auvsim.__file__, auvsim._lib._name, auvsim.version())') \
    || fail "import auvsim from the prefix"
  case "$where" in "$prefix"*"$prefix"*) ;; *) fail "Python used another copy: $where";; esac
  ok "import auvsim from the prefix: $where"
  PYTHONPATH=$(dirname "$pydir") "$python" "$src/examples/python/pid_turn_dive.py" >"$tmp/py.out" \
    || { cat "$tmp/py.out"; fail "examples/python/pid_turn_dive.py"; }
  ok "examples/python/pid_turn_dive.py from the prefix: $(grep '^final' "$tmp/py.out")"
fi

# 4. The prefix moved: pkg-config and Python still find it.
mv "$prefix" "$tmp/moved"
moved_lib=${libdir/#$prefix/$tmp/moved}
libs=$(PKG_CONFIG_PATH="$moved_lib/pkgconfig" pkg-config --libs auvsim)
case "$libs" in *"$tmp/moved"*) ;; *) fail "auvsim.pc is not relocatable: $libs";; esac
if [ -n "$python" ]; then
  PYTHONPATH=$(dirname "${pydir/#$prefix/$tmp/moved}") "$python" -c \
    'import auvsim; assert "/moved/" in auvsim._lib._name, auvsim._lib._name' \
    || fail "the Python package does not follow a moved prefix"
fi
ok "a moved prefix: pkg-config gives $libs; Python follows"
echo "all install checks passed"
