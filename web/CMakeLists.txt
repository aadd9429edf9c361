# prime_web: the workbench's HTTP server (prime serve): routes and JSON mapping over the
# engine, the renderer and the learned evaluator. server.cpp is the only file that
# includes httplib.h (its <resolv.h> breaks Eigen), and it includes no engine geometry.
# Replies are compressed here with measured settings (web/compression.h), not by httplib.
add_library(prime_web STATIC server.cpp workbench.cpp request_parsing.cpp json_views.cpp reply_budget.cpp failure_jobs.cpp work_queue.cpp static_files.cpp compression.cpp
            runs.cpp served_models.cpp limits.cpp cache_budget.cpp)
target_include_directories(prime_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prime_web
  PUBLIC prime_engine prime_pipeline nlohmann_json::nlohmann_json
  PRIVATE prime_io prime_figures prime_evaluator PkgConfig::HTTPLIB PkgConfig::BROTLIENC ZLIB::ZLIB)
