# Build type "Sanitize": AddressSanitizer + UndefinedBehaviorSanitizer, with optimisation so the
# suite stays fast. Select it with `scripts/test --sanitize` (or -DCMAKE_BUILD_TYPE=Sanitize).
set(CMAKE_CXX_FLAGS_SANITIZE
    "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
    CACHE STRING "Flags for the Sanitize build type" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)
mark_as_advanced(CMAKE_CXX_FLAGS_SANITIZE CMAKE_EXE_LINKER_FLAGS_SANITIZE
                 CMAKE_SHARED_LINKER_FLAGS_SANITIZE)

# Build type "Fuzz" (clang only): the libFuzzer target tests/fuzz/fuzz_readers with
# AddressSanitizer and UndefinedBehaviorSanitizer; the libraries get coverage instrumentation.
# `scripts/fuzz` configures build/fuzz with it.
set(CMAKE_CXX_FLAGS_FUZZ
    "-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
    CACHE STRING "Flags for the Fuzz build type" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_FUZZ "-fsanitize=address,undefined" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_FUZZ "-fsanitize=address,undefined" CACHE STRING "" FORCE)
mark_as_advanced(CMAKE_CXX_FLAGS_FUZZ CMAKE_EXE_LINKER_FLAGS_FUZZ CMAKE_SHARED_LINKER_FLAGS_FUZZ)

# Build type "Tsan": ThreadSanitizer (-DCMAKE_BUILD_TYPE=Tsan), run by `scripts/test --tsan`.
# Debian's oneTBB is not instrumented, so the synchronisation inside libtbb is invisible and TSan
# reports races in TBB's own inline partitioner on every parallel_for: scripts/test loads a
# oneTBB built with -fsanitize=thread from Debian's source of the same release (scripts/tsan-tbb)
# in its place, and suppresses only reports with a frame in Debian's uninstrumented libopenvdb
# (tests/tsan.supp).
set(CMAKE_CXX_FLAGS_TSAN "-O1 -g -fno-omit-frame-pointer -fsanitize=thread" CACHE STRING "Flags for the Tsan build type" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_TSAN "-fsanitize=thread" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_TSAN "-fsanitize=thread" CACHE STRING "" FORCE)
mark_as_advanced(CMAKE_CXX_FLAGS_TSAN CMAKE_EXE_LINKER_FLAGS_TSAN CMAKE_SHARED_LINKER_FLAGS_TSAN)
