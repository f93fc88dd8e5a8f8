# Fuzz targets, one per reader (readers.cpp). Every build replays the committed corpora
# (corpus/<target>: seeds and the inputs that once failed) under CTest; TOGRASP_FUZZ=ON
# (clang) also builds the libFuzzer binary that scripts/fuzz.sh runs.
set(targets pcd ply_cloud obj stl ply_mesh png jpeg binvox grasps categories gripper intrinsics
            robot urdf graspit_hand tflite)
add_library(tograsp_fuzz_readers OBJECT readers.cpp)
target_link_libraries(tograsp_fuzz_readers PUBLIC tograsp::robot tograsp::grasp tograsp::tflite opencv_imgcodecs
                                           PRIVATE tograsp_flags)
add_executable(tograsp_fuzz_replay replay.cpp)
target_link_libraries(tograsp_fuzz_replay PRIVATE tograsp_fuzz_readers tograsp_flags)
foreach(target IN LISTS targets)
  add_test(NAME fuzz.${target} COMMAND tograsp_fuzz_replay ${target}
                                       ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
endforeach()
if(TOGRASP_FUZZ)
  add_executable(tograsp_fuzz $<TARGET_OBJECTS:tograsp_fuzz_readers>)
  target_link_libraries(tograsp_fuzz PRIVATE tograsp_fuzz_readers tograsp_flags)
  target_link_options(tograsp_fuzz PRIVATE -fsanitize=fuzzer)
endif()
