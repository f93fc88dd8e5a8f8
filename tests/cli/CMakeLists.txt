# One CTest case per line of cases.txt: bad inputs must fail cleanly (see run_case.sh).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt lines REGEX "^[a-z_]+ \\|")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt)
foreach(line IN LISTS lines)
  string(REGEX MATCH "^[a-z_]+" name "${line}")
  add_test(NAME cli.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_case.sh $<TARGET_FILE:tograsp>
                   ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt ${name})
endforeach()

add_test(NAME cli.reproducible
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproducible.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.hops COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hops.sh $<TARGET_FILE:tograsp>)
add_test(NAME cli.mine COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mine.sh $<TARGET_FILE:tograsp>)
# The CLI links Ceres, whose Debian package drags in ATLAS: LibTorch must still get OpenBLAS.
add_test(NAME cli.fast_blas
         COMMAND bash -c "! $<TARGET_FILE:tograsp> hand info 2>&1 >/dev/null | grep -q 'slow BLAS'")
