# Benchmarks measure speed; tests never assert wall-clock limits. Not run by ctest.
find_package(benchmark REQUIRED)
add_executable(map_index_bench map_index_bench.cpp)
target_link_libraries(map_index_bench PRIVATE prime_io benchmark::benchmark)
target_compile_definitions(map_index_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(generator_bench generator_bench.cpp legacy_generator.cpp)
target_link_libraries(generator_bench PRIVATE prime_io prime_param_catalog benchmark::benchmark)
target_compile_definitions(generator_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(evaluator_bench evaluator_bench.cpp)
target_link_libraries(evaluator_bench PRIVATE prime_evaluator prime_io prime_param_catalog torch benchmark::benchmark)
target_compile_definitions(evaluator_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE prime_figures prime_param_catalog benchmark::benchmark)

add_executable(web_bench web_bench.cpp)
target_link_libraries(web_bench PRIVATE prime_web prime_evaluator prime_io prime_param_catalog PkgConfig::HTTPLIB PkgConfig::BROTLIENC nlohmann_json::nlohmann_json
                                        benchmark::benchmark)
target_compile_definitions(web_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(av2_read_bench av2_read_bench.cpp)
target_link_libraries(av2_read_bench PRIVATE prime_io benchmark::benchmark)
target_compile_definitions(av2_read_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(commonroad_bench commonroad_bench.cpp)
target_link_libraries(commonroad_bench PRIVATE prime_io benchmark::benchmark)
target_compile_definitions(commonroad_bench PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
