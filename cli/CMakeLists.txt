# prime_cli_options: the option layer (declarations on CLI11, value checks, generated help,
# exit statuses), a library of its own so that its tests run in-process.
add_library(prime_cli_options STATIC ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp)
target_include_directories(prime_cli_options PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(prime_cli_options PUBLIC prime_engine CLI11::CLI11)

file(GLOB PRIME_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PRIME_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp)
add_executable(prime ${PRIME_CLI_SOURCES})
target_link_libraries(prime PRIVATE prime_cli_options prime_pipeline prime_io prime_figures prime_evaluator prime_web torch
                                    nlohmann_json::nlohmann_json)
set_target_properties(prime PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
