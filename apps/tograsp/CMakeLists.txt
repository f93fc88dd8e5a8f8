# tograsp-cli holds every command; tograsp, the command users type, hands its arguments over
# to it and answers --help and --version itself (launcher.cpp says why).
add_executable(tograsp_cli main.cpp cmd_objects.cpp cmd_hand.cpp cmd_grasps.cpp cmd_synth.cpp cmd_hops.cpp cmd_seg.cpp cmd_mine.cpp cmd_stability.cpp cmd_tog.cpp cmd_regions.cpp cmd_grasp.cpp cmd_bench.cpp cmd_demo.cpp demo_config.cpp cmd_merge.cpp cmd_hands.cpp)
set_target_properties(tograsp_cli PROPERTIES OUTPUT_NAME tograsp-cli)
target_link_libraries(tograsp_cli PRIVATE tograsp_flags)
target_compile_definitions(tograsp_cli PRIVATE TOGRASP_VERSION="${PROJECT_VERSION}"
                                               TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
target_include_directories(tograsp_cli PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(tograsp_cli PRIVATE tograsp::dataset tograsp::nets tograsp::mine tograsp::sim tograsp::robot tograsp::eval tograsp::hands opencv_imgcodecs opencv_imgproc CLI11::CLI11)

set(help_header ${PROJECT_BINARY_DIR}/generated/tograsp_help.hpp)
add_custom_command(OUTPUT ${help_header}
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:tograsp_cli> -DOUT=${help_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_help.cmake
  DEPENDS tograsp_cli ${CMAKE_CURRENT_SOURCE_DIR}/embed_help.cmake
  COMMENT "Taking tograsp-cli's --help and --version text")
add_executable(tograsp launcher.cpp ${help_header})
target_link_libraries(tograsp PRIVATE tograsp_flags)
target_include_directories(tograsp PRIVATE ${PROJECT_BINARY_DIR}/generated)
install(TARGETS tograsp tograsp_cli RUNTIME DESTINATION bin)
