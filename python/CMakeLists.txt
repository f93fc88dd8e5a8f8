# The Python module `tograsp` (pybind11): build/python/tograsp*.so, importable with
# PYTHONPATH=build/python; `cmake --install` puts it in the prefix's dist-packages, where
# Debian's python3 finds it (/usr/local/lib/python3.X/dist-packages by default).
# NO_EXTRAS: no link-time optimisation of a module that links every static library (minutes).
pybind11_add_module(tograsp_python MODULE NO_EXTRAS tograsp_module.cpp conversion.cpp models.cpp
                    bind_core.cpp bind_geometry.cpp bind_objects.cpp bind_sim.cpp bind_robot.cpp
                    bind_hops.cpp bind_mine.cpp bind_hands.cpp)
set_target_properties(tograsp_python PROPERTIES OUTPUT_NAME tograsp
                                                LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(tograsp_python PRIVATE tograsp_flags tograsp::robot tograsp::nets
                                             tograsp::hands tograsp::mine tograsp::sim opencv_imgproc opencv_imgcodecs)
target_compile_definitions(tograsp_python PRIVATE TOGRASP_VERSION="${PROJECT_VERSION}"
                                                  TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
install(TARGETS tograsp_python
        LIBRARY DESTINATION lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
