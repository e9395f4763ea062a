# CMPFLOW_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on everything this tree builds
# (the project's code; third-party libraries stay as Debian ships them), and the libFuzzer
# harnesses of tests/fuzz. Meant for clang (Debian's clang 14 and libfuzzer-14-dev); with another
# compiler the sanitizers still apply but the fuzzers are not built.
#
# UBSan stops at the first report (-fno-sanitize-recover), so that CTest sees a failure, not a
# line in a log. -O1 -g: readable stacks at a speed the test suite can afford; assertions stay on
# (configure with CMAKE_BUILD_TYPE=Debug, as ./run.sh test-sanitize does, for Eigen's bounds checks).
set(cmpflow_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
add_compile_options(${cmpflow_sanitize_flags} -O1 -g)
add_link_options(-fsanitize=address,undefined)

set(CMPFLOW_FUZZ OFF)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_cxx_source_compiles("
    #include <cstddef>
    #include <cstdint>
    extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }"
    CMPFLOW_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(CMPFLOW_HAVE_LIBFUZZER)
    set(CMPFLOW_FUZZ ON)
    # Coverage feedback from the libraries the harnesses drive, not only from the harnesses.
    add_compile_options(-fsanitize=fuzzer-no-link)
  else()
    message(WARNING "libFuzzer not found (Debian: libfuzzer-14-dev): tests/fuzz is not built")
  endif()
else()
  message(WARNING "CMPFLOW_SANITIZE with ${CMAKE_CXX_COMPILER_ID}: the fuzzers need clang")
endif()
