file(GLOB PRIME_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(prime ${PRIME_CLI_SOURCES})
target_link_libraries(prime PRIVATE prime_pipeline prime_io prime_figures prime_evaluator prime_web torch nlohmann_json::nlohmann_json CLI11::CLI11)
set_target_properties(prime PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
