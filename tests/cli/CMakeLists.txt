# One CTest case per line of cases.txt: bad inputs must fail cleanly (see run_case.sh).
# Only the names are taken into a CMake list: the patterns' brackets would break its splitting.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt cases)
string(REGEX MATCHALL "\n[a-z_]+ \\|" heads "\n${cases}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt)
foreach(head IN LISTS heads)
  string(REGEX MATCH "[a-z_]+" name "${head}")
  add_test(NAME cli.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_case.sh $<TARGET_FILE:tograsp>
                   ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt ${name})
endforeach()

add_test(NAME cli.reproducible
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproducible.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.hops COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hops.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shards.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.mine COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mine.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/disk_full.sh $<TARGET_FILE:tograsp>)
set_tests_properties(cli.disk_full PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli.train_models
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_models.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.hands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hands.sh $<TARGET_FILE:tograsp>
                                  ${TOGRASP_SHARED_DATA})
set_tests_properties(cli.hands PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli.serve COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve.sh $<TARGET_FILE:tograsp>)
# The CLI links Ceres, whose Debian package drags in ATLAS: LibTorch must still get OpenBLAS.
add_test(NAME cli.fast_blas
         COMMAND bash -c "! $<TARGET_FILE:tograsp> hand info 2>&1 >/dev/null | grep -q 'slow BLAS'")
add_test(NAME cli.launcher COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/launcher.sh
                                   $<TARGET_FILE:tograsp> $<TARGET_FILE:tograsp_cli>)
