# prime_pipeline: between the engine and the front ends (cli/, web/). It owns walking a
# dataset's samples (scene lists, splits, limits, shards), resolving one sample, the
# Forecaster registry (PRIME, baselines, imported predictions), the benchmark time grid,
# scoring against the truth, the failure scan and shard files. No HTTP, no argument parsing.
file(GLOB_RECURSE PRIME_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(prime_pipeline STATIC ${PRIME_PIPELINE_SOURCES})
target_include_directories(prime_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_pipeline PUBLIC prime_io prime_engine prime_evaluator nlohmann_json::nlohmann_json)
