add_executable(tograsp main.cpp cmd_objects.cpp cmd_hand.cpp cmd_grasps.cpp cmd_synth.cpp cmd_hops.cpp cmd_seg.cpp cmd_mine.cpp cmd_stability.cpp cmd_tog.cpp cmd_regions.cpp cmd_grasp.cpp cmd_bench.cpp cmd_demo.cpp cmd_merge.cpp cmd_hands.cpp)
target_link_libraries(tograsp PRIVATE tograsp_flags)
target_compile_definitions(tograsp PRIVATE TOGRASP_VERSION="${PROJECT_VERSION}"
                                           TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
target_include_directories(tograsp PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(tograsp PRIVATE tograsp::dataset tograsp::nets tograsp::mine tograsp::sim tograsp::robot tograsp::eval tograsp::hands opencv_imgcodecs opencv_imgproc CLI11::CLI11)
