# Benchmarks (never timed assertions in tests). Run bench/pose_report.sh for the figures.
if(TARGET benchmark::benchmark)
  add_executable(idvo_bench_pose_report pose_report_bench.cc)
  target_link_libraries(idvo_bench_pose_report PRIVATE idvo_build_settings idvo::evaluate benchmark::benchmark)
  target_compile_definitions(idvo_bench_pose_report PRIVATE IDVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
add_executable(idvo_tile_trajectory tile_trajectory.cc)
target_link_libraries(idvo_tile_trajectory PRIVATE idvo_build_settings idvo::evaluate)
if(TARGET benchmark::benchmark)
  add_executable(idvo_bench_synth synth_bench.cc)
  target_link_libraries(idvo_bench_synth PRIVATE idvo_build_settings idvo::synth benchmark::benchmark TBB::tbb
                        opencv_imgcodecs)
endif()
if(TARGET benchmark::benchmark)
  add_executable(idvo_bench_store store_bench.cc)
  target_link_libraries(idvo_bench_store PRIVATE idvo_build_settings idvo::synth benchmark::benchmark
                        opencv_imgcodecs opencv_imgproc HDF5::HDF5)
endif()
