tograsp_module(core
  SOURCES core/error.cpp core/log.cpp core/rng.cpp core/files.cpp core/progress.cpp
          core/declared.cpp
          core/parallel.cpp core/config.cpp core/image.cpp core/parts.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json spdlog::spdlog opencv_core
  PRIVATE_DEPS yaml-cpp opencv_imgcodecs opencv_imgproc PNG::PNG JPEG::JPEG)
find_package(Threads REQUIRED)
target_link_libraries(tograsp_core PUBLIC Threads::Threads)
target_compile_definitions(tograsp_core PRIVATE TOGRASP_VERSION="${PROJECT_VERSION}")

tograsp_module(geometry
  SOURCES geometry/transform.cpp geometry/symmetry.cpp geometry/mesh.cpp geometry/mesh_io.cpp
          geometry/sampling.cpp geometry/voxel.cpp geometry/shapes.cpp
          geometry/distance_field.cpp
  PUBLIC_DEPS tograsp::core Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp)

# Configs compiled into the binary, so that the CLI works from any directory.
set(TOGRASP_GENERATED ${PROJECT_BINARY_DIR}/generated)
file(READ ${PROJECT_SOURCE_DIR}/configs/categories.yaml TOGRASP_CATEGORIES_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/demo.yaml TOGRASP_DEMO_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/rules.yaml TOGRASP_RULES_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/hand.yaml TOGRASP_HAND_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/gripper.yaml TOGRASP_GRIPPER_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/ycb.yaml TOGRASP_YCB_YAML)
file(READ ${PROJECT_SOURCE_DIR}/configs/execution.yaml TOGRASP_EXECUTION_YAML)
configure_file(${PROJECT_SOURCE_DIR}/cmake/builtin_configs.hpp.in
               ${TOGRASP_GENERATED}/tograsp_builtin_configs.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/configs/categories.yaml ${PROJECT_SOURCE_DIR}/configs/demo.yaml
             ${PROJECT_SOURCE_DIR}/configs/rules.yaml ${PROJECT_SOURCE_DIR}/configs/hand.yaml
             ${PROJECT_SOURCE_DIR}/configs/gripper.yaml ${PROJECT_SOURCE_DIR}/configs/ycb.yaml
             ${PROJECT_SOURCE_DIR}/configs/execution.yaml)

tograsp_module(objects
  SOURCES objects/category.cpp objects/generators.cpp objects/library.cpp objects/import.cpp
          objects/sheet.cpp objects/part_boxes.cpp objects/procedural_library.cpp
  PUBLIC_DEPS tograsp::geometry
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(tograsp_objects PRIVATE ${TOGRASP_GENERATED})

tograsp_module(hand
  SOURCES hand/hand_model.cpp hand/ik.cpp hand/graspit.cpp
  PUBLIC_DEPS tograsp::geometry
  PRIVATE_DEPS Ceres::ceres tinyxml2::tinyxml2)


tograsp_module(grasp
  SOURCES grasp/rules.cpp grasp/eigengrasp.cpp grasp/quality.cpp grasp/planner.cpp
    grasp/human_grasp_io.cpp grasp/plan_library.cpp
    grasp/representation.cpp grasp/gripper.cpp grasp/closing_region.cpp
  PUBLIC_DEPS tograsp::hand tograsp::objects
  PRIVATE_DEPS Qhull::qhullcpp Qhull::qhull_r)
target_include_directories(tograsp_grasp PRIVATE ${TOGRASP_GENERATED})

tograsp_module(render
  SOURCES render/renderer.cpp render/hand_instances.cpp render/overlay.cpp render/colour_map.cpp
  PUBLIC_DEPS tograsp::hand opencv_core
  PRIVATE_DEPS tograsp::objects embree opencv_imgproc)

tograsp_module(dataset
  SOURCES dataset/synth.cpp dataset/writer.cpp dataset/reader.cpp dataset/network_input.cpp
    dataset/fhb.cpp dataset/activity.cpp dataset/mined.cpp dataset/points_png.cpp
  PUBLIC_DEPS tograsp::grasp tograsp::render opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)

tograsp_module(nets
  SOURCES nets/runtime.cpp nets/hops.cpp nets/hops_losses.cpp nets/hops_train.cpp nets/hops_eval.cpp
    nets/hops_predict.cpp nets/seg.cpp nets/checkpoint.cpp
    nets/tog_net.cpp nets/tog_train.cpp nets/tog_model.cpp nets/tog_data.cpp nets/distributed.cpp
  PUBLIC_DEPS tograsp::dataset tograsp::hand ${TORCH_LIBRARIES}
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)

tograsp_module(tflite
  SOURCES tflite/schema.cpp tflite/kernels.cpp tflite/model.cpp
  PUBLIC_DEPS tograsp::core
  PRIVATE_DEPS ${TORCH_LIBRARIES} flatbuffers::flatbuffers)

tograsp_module(hands
  SOURCES hands/detect.cpp hands/fit.cpp hands/object.cpp
  PUBLIC_DEPS tograsp::hand tograsp::render opencv_core
  PRIVATE_DEPS tograsp::tflite opencv_imgproc)

tograsp_module(mine
  SOURCES mine/preprocess.cpp mine/settle.cpp mine/miner.cpp mine/overlay.cpp mine/mining.cpp
          mine/distribution.cpp mine/evaluate.cpp
  PUBLIC_DEPS tograsp::grasp tograsp::render tograsp::hands opencv_core
  PRIVATE_DEPS tograsp::nets tograsp::dataset opencv_dnn opencv_imgproc
               opencv_imgcodecs)

tograsp_module(sim
  SOURCES sim/stability.cpp sim/execution.cpp
  PUBLIC_DEPS tograsp::grasp
  PRIVATE_DEPS mujoco::mujoco)
target_include_directories(tograsp_sim PRIVATE ${TOGRASP_GENERATED})

tograsp_module(robot
  SOURCES robot/view.cpp robot/tag.cpp robot/simulate.cpp robot/segment.cpp robot/arm.cpp robot/scorer.cpp robot/select.cpp
          robot/pipeline.cpp
          robot/report.cpp
  PUBLIC_DEPS tograsp::render tograsp::grasp opencv_core
  PRIVATE_DEPS tograsp::nets apriltag::apriltag ${PCL_LIBRARIES} ${orocos_kdl_LIBRARIES}
               ${TOGRASP_KDL_PARSER} ${urdfdom_LIBRARIES} opencv_imgproc opencv_imgcodecs)
target_include_directories(tograsp_robot SYSTEM PRIVATE ${PCL_INCLUDE_DIRS}
                           ${TOGRASP_KDL_PARSER_INCLUDE} ${urdfdom_INCLUDE_DIRS})
target_compile_definitions(tograsp_robot PRIVATE ${PCL_DEFINITIONS})

tograsp_module(eval
  SOURCES eval/scene.cpp eval/execution.cpp eval/view_labels.cpp eval/report.cpp
  PUBLIC_DEPS tograsp::robot tograsp::grasp
  PRIVATE_DEPS tograsp::sim)

