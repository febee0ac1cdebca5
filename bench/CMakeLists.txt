find_package(benchmark REQUIRED)

# Every bench/<module>.cpp is one Google Benchmark program: mrfluid_bench_<module>.
file(GLOB mrfluid_bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${mrfluid_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(mrfluid_bench_${name} ${src})
  target_link_libraries(mrfluid_bench_${name} PRIVATE mrfluid_native benchmark::benchmark)
endforeach()
