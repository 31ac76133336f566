# Sourced by deploy/sanitize.sh and deploy/fuzz.sh: the one configuration of the sanitizer
# tree, so that both scripts can share it (CI builds it once: the test suite and the fuzz
# targets from the same objects).
#
# clang, because libFuzzer is clang's; ASan + UBSan (every UB report fatal) at -O1 -g, with
# libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link) in every library, which
# the test executables carry but do not use. Debian's libraries (gRPC, protobuf, Abseil,
# CHOLMOD, OpenBLAS) stay uninstrumented: ASan still checks every access our code makes
# into their memory, and they are linked against the same libstdc++ as with gcc.
# Benchmarks on, as in the normal build: tests/bench tests the trade-off study's library.
# A unity build (CMake batches of a target's sources compiled as one file): instrumented
# compiles cost most of this tree's time, and the headers and templates our small files share
# are then parsed and instrumented once per batch instead of once per file. So within one
# target no two .cpp files may give the same name to different things in an anonymous
# namespace; protoc's generated files do, and their library opts out.
configure_sanitizer_tree() {
  local build_dir="$1"
  cmake -S . -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DMODALFOLD_WERROR=ON \
    -DMODALFOLD_SANITIZE=address,undefined -DMODALFOLD_FUZZ=ON -DMODALFOLD_BUILD_BENCHMARKS=ON -DCMAKE_UNITY_BUILD=ON \
    "${@:2}"
}
