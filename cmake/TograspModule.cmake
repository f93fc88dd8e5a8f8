# tograsp_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per module, target tograsp_<name>, alias tograsp::<name>.
function(tograsp_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tograsp_${name})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(tograsp::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
endfunction()

# tograsp_test(<module> SOURCES ... [DEPS ...]): one GoogleTest executable per module.
function(tograsp_test module)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  set(target test_${module})
  add_executable(${target} ${T_SOURCES})
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_libraries(${target} PRIVATE tograsp::${module} ${T_DEPS} tograsp_testing Eigen3::Eigen
                                          GTest::gtest_main)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "TOGRASP_DATA=${TOGRASP_SHARED_DATA}")
endfunction()
