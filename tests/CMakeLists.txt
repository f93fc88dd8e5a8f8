include(GoogleTest)
add_library(tograsp_testing INTERFACE)
target_include_directories(tograsp_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

tograsp_test(core SOURCES core/test_core.cpp DEPS opencv_imgcodecs ZLIB::ZLIB)
tograsp_test(geometry SOURCES geometry/test_geometry.cpp geometry/test_voxel.cpp
                               geometry/test_distance_field.cpp)
tograsp_test(objects SOURCES objects/test_objects.cpp)
tograsp_test(hand SOURCES hand/test_hand.cpp)
tograsp_test(grasp SOURCES grasp/test_grasp.cpp grasp/test_closing_region.cpp)
target_compile_definitions(test_grasp PRIVATE TOGRASP_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
tograsp_test(render SOURCES render/test_render.cpp)
tograsp_test(dataset SOURCES dataset/test_synth.cpp dataset/test_fhb.cpp dataset/test_activity.cpp
  dataset/test_mined.cpp dataset/test_points_png.cpp)
tograsp_test(nets SOURCES nets/test_runtime.cpp nets/test_hops.cpp nets/test_tog.cpp
                           nets/test_release_models.cpp nets/test_seg.cpp DEPS tograsp::geometry)
target_compile_definitions(test_nets PRIVATE TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                                            TOGRASP_CONFIGS="${PROJECT_SOURCE_DIR}/configs")
# The release models' files against models/SHA256SUMS and MODELS.md (skipped without models).
add_test(NAME release_model_sums COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/release/sums.sh
                                         ${PROJECT_SOURCE_DIR}/models)
set_tests_properties(release_model_sums PROPERTIES SKIP_RETURN_CODE 77)
tograsp_test(sim SOURCES sim/test_stability.cpp sim/test_execution.cpp)
find_package(ONNX REQUIRED)  # the protobuf classes, to write a test model
tograsp_test(mine SOURCES mine/test_mine.cpp DEPS onnx_proto)

add_subdirectory(cli)
tograsp_test(robot SOURCES robot/test_robot.cpp robot/test_cloud_files.cpp DEPS tograsp::objects)
target_compile_definitions(test_robot PRIVATE TOGRASP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# PCL's writers (in test_cloud_files.cpp only), to check our readers on every encoding.
target_include_directories(test_robot SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(test_robot PRIVATE ${PCL_LIBRARIES})
# The real clouds of ../shared/data through `tograsp grasp` (skipped without them).
add_test(NAME robot.real_clouds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robot/real_clouds.sh
                                        $<TARGET_FILE:tograsp> ${TOGRASP_SHARED_DATA})
set_tests_properties(robot.real_clouds PROPERTIES SKIP_RETURN_CODE 77)
tograsp_test(eval SOURCES eval/test_eval.cpp DEPS tograsp::objects)
target_compile_definitions(test_eval PRIVATE TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# scripts/slurm on a single-node Slurm this test starts (skipped without Slurm or root).
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm.sh $<TARGET_FILE:tograsp>)
set_tests_properties(slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# analysis/rank_rules.py and diagnose_study.py (on bench tog --study output) on hand-made views.
add_test(NAME analysis.rank_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/analysis/rank_rules.sh
                                          ${PROJECT_SOURCE_DIR}/analysis)
tograsp_test(tflite SOURCES tflite/test_tflite.cpp DEPS flatbuffers::flatbuffers tograsp::core opencv_imgcodecs opencv_imgproc)
target_compile_definitions(test_tflite PRIVATE TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                                              TOGRASP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
tograsp_test(hands SOURCES hands/test_hands.cpp DEPS opencv_imgcodecs opencv_imgproc)
target_compile_definitions(test_hands PRIVATE TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# The Python module (tests/python, pytest) against the CLI on the same inputs.
if(TOGRASP_BUILD_PYTHON)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TOGRASP_CLI=$<TARGET_FILE:tograsp>;TOGRASP_DATA=${TOGRASP_SHARED_DATA}"
    TIMEOUT 600)
  # analysis/robust_labels.py (numpy) on hand-made robust view labels.
  add_test(NAME analysis.robust_labels
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/analysis/robust_labels.sh
                   ${PROJECT_SOURCE_DIR}/analysis ${Python_EXECUTABLE})
  # analysis/contact_probe.py (numpy, scikit-learn) on a hand-made study.
  add_test(NAME analysis.contact_probe
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/analysis/contact_probe.sh
                   ${PROJECT_SOURCE_DIR}/analysis ${Python_EXECUTABLE})
endif()
