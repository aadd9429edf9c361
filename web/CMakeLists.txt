# prime_web_requests: reading requests into the plain request structs (request_parsing.h),
# the limits they are checked against and the JSON views those name (state columns). It
# needs neither the evaluator nor HTTP, so the fuzz harnesses (built by clang, which cannot
# compile libtorch's headers) link it alone.
add_library(prime_web_requests STATIC request_parsing.cpp json_views.cpp limits.cpp)
target_include_directories(prime_web_requests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_web_requests PUBLIC prime_pipeline_core prime_figures prime_io prime_engine nlohmann_json::nlohmann_json)

# prime_web: the workbench's HTTP server (prime serve): routes and JSON mapping over the
# engine, the renderer and the learned evaluator. server.cpp is the only file that
# includes httplib.h (its <resolv.h> breaks Eigen), and it includes no engine geometry.
# Replies are compressed here with measured settings (web/compression.h), not by httplib.
add_library(prime_web STATIC server.cpp workbench.cpp reply_budget.cpp failure_jobs.cpp work_queue.cpp static_files.cpp compression.cpp
            runs.cpp served_models.cpp cache_budget.cpp)
target_include_directories(prime_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_web
  PUBLIC prime_web_requests prime_engine prime_pipeline nlohmann_json::nlohmann_json
  PRIVATE prime_io prime_figures prime_evaluator PkgConfig::HTTPLIB PkgConfig::BROTLIENC ZLIB::ZLIB)
