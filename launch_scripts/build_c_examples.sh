#!/usr/bin/env bash
# Builds the C library (libtdroute.a / libtdroute.so, header router/capi/include/tdroute.h), a
# pkg-config file for it, and the C and C++ examples, all in release:
#
#   target/release/libtdroute.{a,so}
#   target/release/pkgconfig/tdroute.pc
#   target/release/c-examples/tdroute_ask      (examples/c/tdroute_ask.c, linked statically)
#   target/release/c-examples/tdroute_track    (examples/cpp/tdroute_track.cpp, C++20)
#   target/release/c-examples/tdroute_bench    (examples/c/tdroute_bench.c: round trips)
#
# It also builds the release router and predictor the examples join. Compilers: $CC (default
# cc) and $CXX (default c++); Debian's gcc and g++ (installed with apt if missing and root).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
cargo build --release --locked -p tdroute-capi -p tdroute-router -p tdroute-predictor
CC=${CC:-cc}
CXX=${CXX:-c++}
if ! command -v "$CC" >/dev/null || ! command -v "$CXX" >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get install -y -qq gcc g++ >/dev/null
    else
        echo "build_c_examples.sh: need a C and a C++ compiler ($CC, $CXX): install gcc and g++" >&2
        exit 1
    fi
fi
lib="$root/target/release"
out="$lib/c-examples"
mkdir -p "$out" "$lib/pkgconfig"
# The system libraries a Rust staticlib needs, as rustc prints them for this target.
native=$(cargo rustc --release --locked -p tdroute-capi --lib --crate-type staticlib -- --print native-static-libs 2>&1 \
    | sed -n 's/.*native-static-libs: //p' | tail -n 1)
[ -n "$native" ] || native="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"
cat > "$lib/pkgconfig/tdroute.pc" <<PC
prefix=$root
libdir=$lib
includedir=$root/router/capi/include

Name: tdroute
Description: tdroute C API: routes, replan updates and zero-copy snapshots from a running tdroute router
Version: $(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)
Cflags: -I\${includedir}
Libs: \${libdir}/libtdroute.a $native
PC
warn="-Wall -Wextra -Werror"
"$CC" -std=c11 $warn -O2 -g -I router/capi/include examples/c/tdroute_ask.c \
    "$lib/libtdroute.a" $native -o "$out/tdroute_ask"
"$CXX" -std=c++20 $warn -O2 -g -I router/capi/include -I examples/cpp examples/cpp/tdroute_track.cpp \
    "$lib/libtdroute.a" $native -o "$out/tdroute_track"
"$CC" -std=c11 $warn -O2 -g -I router/capi/include examples/c/tdroute_bench.c \
    "$lib/libtdroute.a" $native -o "$out/tdroute_bench"
echo "build_c_examples.sh: built tdroute_ask, tdroute_track and tdroute_bench in $out (pkg-config: $lib/pkgconfig/tdroute.pc)"
