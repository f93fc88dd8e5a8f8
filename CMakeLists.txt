cmake_minimum_required(VERSION 3.22)
project(tograsp VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TOGRASP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TOGRASP_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(TOGRASP_BUILD_PYTHON "Build the Python module (python/, pybind11)" ON)
set(TOGRASP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data"
    CACHE PATH "Third-party test data (tests skip when absent)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(PNG REQUIRED)   # image headers checked before decoding (core::read_image)
find_package(JPEG REQUIRED)
find_package(Torch REQUIRED)
find_package(FlatBuffers REQUIRED)  # TFLite model files (the MediaPipe Hands models)
# Debian's Ceres exports ATLAS (libf77blas, libatlas) as link libraries, and its SuiteSparse
# lookup prefers ATLAS too when it is installed. Linked into our executables they come first in
# symbol lookup, and LibTorch's sgemm_ then binds to ATLAS instead of OpenBLAS.
set(BLA_VENDOR Generic)  # libblas.so: the alternatives choose OpenBLAS at run time
find_package(Ceres REQUIRED)
get_target_property(_ceres_libs Ceres::ceres INTERFACE_LINK_LIBRARIES)
list(FILTER _ceres_libs EXCLUDE REGEX "libf77blas|libatlas")
set_target_properties(Ceres::ceres PROPERTIES INTERFACE_LINK_LIBRARIES "${_ceres_libs}")
find_package(tinyxml2 REQUIRED)
find_package(Qhull REQUIRED)
find_package(embree 3 REQUIRED)
find_package(mujoco REQUIRED)
# The robot side: point clouds, fiducial tags, arm kinematics. PCL's optional VTK is for its
# viewers, which we do not use (and VTK's CMake config wants MPI targets).
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters sample_consensus segmentation features
                                          search kdtree)
find_package(apriltag REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
# kdl_parser's CMake and pkg-config files want ROS's ament and pluginlib: take the library itself.
find_library(TOGRASP_KDL_PARSER kdl_parser REQUIRED)
find_path(TOGRASP_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)

# The Python module is a shared object that links the static module libraries.
if(TOGRASP_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
include(cmake/TograspModule.cmake)

add_subdirectory(src)
add_subdirectory(apps/tograsp)

if(TOGRASP_BUILD_PYTHON)
  # Debian's interpreter, not one a version manager puts first on PATH: the module is built for
  # the python3 that apt installed numpy, pytest and Open3D for.
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 REQUIRED CONFIG)
  add_subdirectory(python)
endif()

if(TOGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()

if(TOGRASP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
