# What every target of ours compiles and links with: warnings, and the sanitizers that
# TOGRASP_SANITIZE names (scripts/sanitize.sh builds the suite with them), and libFuzzer's
# coverage with TOGRASP_FUZZ.
set(TOGRASP_SANITIZE "" CACHE STRING
    "Sanitizers for every tograsp target: address,undefined or thread (empty: none)")
add_library(tograsp_flags INTERFACE)
target_compile_options(tograsp_flags INTERFACE -Wall -Wextra)
if(TOGRASP_SANITIZE)
  target_compile_options(tograsp_flags INTERFACE -fsanitize=${TOGRASP_SANITIZE}
                                                 -fno-omit-frame-pointer -fno-sanitize-recover=all -g1)
  target_link_options(tograsp_flags INTERFACE -fsanitize=${TOGRASP_SANITIZE})
endif()
option(TOGRASP_FUZZ "Instrument for libFuzzer and build fuzz/'s tograsp_fuzz (clang)" OFF)
if(TOGRASP_FUZZ)
  target_compile_options(tograsp_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()

# tograsp_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per module, target tograsp_<name>, alias tograsp::<name>.
function(tograsp_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tograsp_${name})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(tograsp::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} tograsp_flags)
endfunction()

# tograsp_test(<module> SOURCES ... [DEPS ...]): one GoogleTest executable per module.
function(tograsp_test module)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  set(target test_${module})
  add_executable(${target} ${T_SOURCES})
  target_link_libraries(${target} PRIVATE tograsp_flags tograsp::${module} ${T_DEPS} tograsp_testing Eigen3::Eigen
                                          GTest::gtest_main)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "TOGRASP_DATA=${TOGRASP_SHARED_DATA}")
endfunction()
