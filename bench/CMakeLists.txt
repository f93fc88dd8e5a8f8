# tograsp_bench(<name> <libraries>...): bench/<name>.cpp against Google Benchmark, told where
# ../shared/data is.
function(tograsp_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tograsp_flags)
  target_compile_definitions(${name} PRIVATE TOGRASP_SHARED_DATA="${TOGRASP_SHARED_DATA}")
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
endfunction()

tograsp_bench(bench_objects tograsp::objects)
tograsp_bench(bench_blas tograsp::nets ${TORCH_LIBRARIES})
tograsp_bench(bench_grasps tograsp::grasp)
tograsp_bench(bench_render tograsp::render tograsp::objects)
tograsp_bench(bench_hops tograsp::nets)
tograsp_bench(bench_sim tograsp::sim tograsp::objects)
tograsp_bench(bench_tog tograsp::nets)
tograsp_bench(bench_robot tograsp::robot tograsp::nets tograsp::objects)
tograsp_bench(bench_hands tograsp::hands tograsp::nets opencv_imgcodecs)
target_compile_definitions(bench_hands PRIVATE TOGRASP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
