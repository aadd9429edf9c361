# prime_pipeline: between the engine and the front ends (cli/, web/). It owns walking a
# dataset's samples (scene lists, splits, limits, shards), resolving one sample, the
# Forecaster registry (PRIME, baselines, imported predictions), the benchmark time grid,
# scoring against the truth, the failure scan and shard files. No HTTP, no argument parsing.
# prime_param_catalog: every stage's declared tunables in one list (prime params, --param,
# /api/params, the sliders). It includes every stage's settings, so it sits above the engine,
# here; a target of its own because it needs prime_engine only, so the engine's tests and
# benchmarks link it without libtorch.
add_library(prime_param_catalog STATIC ${CMAKE_CURRENT_SOURCE_DIR}/param_catalog.cpp)
target_include_directories(prime_param_catalog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_param_catalog PUBLIC prime_engine)

# prime_pipeline_core: the parts that need neither the Forecaster registry nor libtorch (the
# benchmark settings, walking a dataset's samples, shard files, the exchange form), so that
# what links only them (the web API's request parsing, the fuzz harnesses, which clang
# builds and clang cannot compile libtorch's headers) builds without the evaluator.
set(PRIME_PIPELINE_CORE_SOURCES run_settings.cpp sample_selection.cpp shard_files.cpp exchange_form.cpp)
list(TRANSFORM PRIME_PIPELINE_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(prime_pipeline_core STATIC ${PRIME_PIPELINE_CORE_SOURCES})
target_include_directories(prime_pipeline_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_pipeline_core PUBLIC prime_io prime_engine nlohmann_json::nlohmann_json)

file(GLOB_RECURSE PRIME_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PRIME_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/param_catalog.cpp ${PRIME_PIPELINE_CORE_SOURCES})
add_library(prime_pipeline STATIC ${PRIME_PIPELINE_SOURCES})
target_include_directories(prime_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_pipeline PUBLIC prime_pipeline_core prime_param_catalog prime_io prime_engine prime_evaluator
                                            nlohmann_json::nlohmann_json)
