# Coverage-guided fuzzing of every reader and of the web API's request parsing (README.md, Reliability).
# With PRIME_FUZZ=ON (clang) each harness NAME_fuzz.cpp becomes fuzz/fuzz_NAME, a libFuzzer
# program with ASan + UBSan, and ctest runs it for a few seconds (fuzz.NAME). In the normal
# build it becomes fuzz/fuzz_NAME_replay, which ctest runs over the regression inputs in
# regression/NAME/ (fuzz_regression.NAME), so every input a fuzzer ever broke stays a test.
#
# Adding a harness: NAME_fuzz.cpp (with its "// fuzz-seeds:" lines) plus one line below.
#
# A harness links no library that needs libtorch: libtorch 1.13's headers do not compile
# with clang 14 in C++20 mode (incomplete c10::IValue in std::vector). The exchange form
# and the web API's request parsing therefore live in prime_pipeline_core and
# prime_web_requests, apart from the evaluator.

set(PRIME_FUZZ_SECONDS 5 CACHE STRING "Seconds ctest runs each fuzz target (PRIME_FUZZ=ON)")

function(prime_fuzz_target name)
  set(libraries ${ARGN})
  set(harness ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  set(regression ${CMAKE_CURRENT_SOURCE_DIR}/regression/${name})
  if(PRIME_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${harness})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${harness} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  endif()
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${exe} PRIVATE ${libraries})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  if(PRIME_FUZZ)
    add_test(NAME fuzz.${name}
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_target.sh $<TARGET_FILE:${exe}> ${name} ${PRIME_FUZZ_SECONDS}
                     ${PROJECT_BINARY_DIR}/fuzz/runs ${PROJECT_BINARY_DIR}/fuzz/seeds ${regression}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(fuzz.${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds TIMEOUT 300)
    # scripts/fuzz.sh runs the targets listed here.
    file(APPEND ${PROJECT_BINARY_DIR}/fuzz/targets.txt "${name}\n")
  else()
    add_test(NAME fuzz_regression.${name} COMMAND ${exe} ${regression} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
endfunction()

file(REMOVE ${PROJECT_BINARY_DIR}/fuzz/targets.txt)
if(PRIME_FUZZ)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME fuzz.seeds COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py
           ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/fuzz/seeds WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
endif()

prime_fuzz_target(csv_table prime_io)
prime_fuzz_target(av2_map_json prime_io)
prime_fuzz_target(av2_scenario_csv prime_io)
prime_fuzz_target(av2_scenario_parquet prime_io)
prime_fuzz_target(parquet_file prime_io)
prime_fuzz_target(av2_submission prime_io)
prime_fuzz_target(av2_sensor_tracks prime_io)
prime_fuzz_target(commonroad_xml prime_io)
prime_fuzz_target(lanelet2_osm prime_io)
prime_fuzz_target(interaction_csv prime_io)
prime_fuzz_target(exchange_form prime_pipeline_core)
prime_fuzz_target(predict_request prime_web_requests prime_param_catalog)
prime_fuzz_target(figure_query prime_web_requests prime_param_catalog PkgConfig::HTTPLIB)
