add_executable(bench_objects bench_objects.cpp)
target_compile_options(bench_objects PRIVATE -Wall -Wextra)
target_compile_definitions(bench_objects PRIVATE TOGRASP_SHARED_DATA="${TOGRASP_SHARED_DATA}")
target_link_libraries(bench_objects PRIVATE tograsp::objects benchmark::benchmark)

add_executable(bench_blas bench_blas.cpp)
target_compile_options(bench_blas PRIVATE -Wall -Wextra)
target_link_libraries(bench_blas PRIVATE tograsp::nets ${TORCH_LIBRARIES} benchmark::benchmark)

add_executable(bench_grasps bench_grasps.cpp)
target_compile_options(bench_grasps PRIVATE -Wall -Wextra)
target_link_libraries(bench_grasps PRIVATE tograsp::grasp benchmark::benchmark)

add_executable(bench_render bench_render.cpp)
target_compile_options(bench_render PRIVATE -Wall -Wextra)
target_link_libraries(bench_render PRIVATE tograsp::render tograsp::objects benchmark::benchmark)

add_executable(bench_hops bench_hops.cpp)
target_compile_options(bench_hops PRIVATE -Wall -Wextra)
target_link_libraries(bench_hops PRIVATE tograsp::nets benchmark::benchmark)

add_executable(bench_sim bench_sim.cpp)
target_compile_options(bench_sim PRIVATE -Wall -Wextra)
target_link_libraries(bench_sim PRIVATE tograsp::sim tograsp::objects benchmark::benchmark)

add_executable(bench_tog bench_tog.cpp)
target_compile_options(bench_tog PRIVATE -Wall -Wextra)
target_link_libraries(bench_tog PRIVATE tograsp::nets benchmark::benchmark)

add_executable(bench_robot bench_robot.cpp)
target_compile_options(bench_robot PRIVATE -Wall -Wextra)
target_compile_definitions(bench_robot PRIVATE TOGRASP_SHARED_DATA="${TOGRASP_SHARED_DATA}")
target_link_libraries(bench_robot PRIVATE tograsp::robot tograsp::nets tograsp::objects benchmark::benchmark)
