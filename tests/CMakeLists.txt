include(GoogleTest)

# One executable per tree folder (tests mirror the source tree); every *_test.cpp in the
# folder belongs to it, so adding a test file needs no edit here.
function(prime_test_folder name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE PRIME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PRIME_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  # Listing a torch-linked test program's tests took 7 s on the loaded 2-core machine, past
  # the default 5 s discovery limit: give listing time, not only the tests.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 600)
endfunction()

prime_test_folder(engine_tests engine prime_engine prime_param_catalog)
prime_test_folder(io_tests io prime_io nlohmann_json::nlohmann_json)
prime_test_folder(integration_tests integration prime_io prime_param_catalog)
# The one test program that links libtorch (each costs a second to start and a long link); the
# distributed-training test reads model weights with it.
prime_test_folder(evaluator_tests evaluator prime_evaluator prime_io prime_param_catalog torch nlohmann_json::nlohmann_json)
prime_test_folder(cli_tests cli prime_io prime_cli_options nlohmann_json::nlohmann_json)
prime_test_folder(renderer_tests renderer prime_figures prime_io prime_param_catalog PNG::PNG pugixml::pugixml)
# Links libtorch through prime_web's evaluator; the tests run without a model file.
prime_test_folder(web_tests web prime_web prime_io PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                  PkgConfig::BROTLIDEC ZLIB::ZLIB)
# The pipeline library's own tests (links libtorch through the evaluator).
prime_test_folder(pipeline_tests pipeline prime_pipeline)
# cli_tests and renderer_tests run the real binary (the paper figures are checked as users make
# them: `prime render` with default options); web_tests compare the API with it; evaluator_tests
# start data-parallel `prime train` ranks.
foreach(t cli_tests web_tests renderer_tests evaluator_tests)
  if(TARGET ${t})
    add_dependencies(${t} prime)
    target_compile_definitions(${t} PRIVATE PRIME_EXE="$<TARGET_FILE:prime>")
  endif()
endforeach()

# The page in a real browser: headless Debian Chromium driven by playwright-core from
# tests/browser (npm ci there); skipped, not failed, where node or Chromium is missing.
add_test(NAME browser.workbench_page
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_browser_test.sh $<TARGET_FILE:prime> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-artifacts/browser)
set_tests_properties(browser.workbench_page PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK chromium)
# Token mode in the browser: `prime serve --new-token` on 127.0.0.1, the one-time URL, and
# the page (scenes, prediction, downloads, links) working with the cookie it sets.
add_test(NAME browser.token_mode
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_browser_test.sh $<TARGET_FILE:prime> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-artifacts/browser token_browser_test.mjs)
# One Chromium at a time: two at once on a 2-core runner miss their 30 s waits.
set_tests_properties(browser.token_mode PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK chromium)

# The runs tab: three shards of `prime eval --out`, served with --runs; the worst sample of the
# table opens in the view.
add_test(NAME browser.runs_tab
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_browser_test.sh $<TARGET_FILE:prime> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-artifacts/browser runs_browser_test.mjs)
set_tests_properties(browser.runs_tab PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK chromium)

# Serving off loopback without an access token: prime serve refuses to start and says how
# (it would otherwise start and hang until the timeout).
add_test(NAME security.serve_refuses_public_address_without_token
         COMMAND $<TARGET_FILE:prime> serve --host 0.0.0.0 --port 0 --data ${PROJECT_SOURCE_DIR}/samples)
set_tests_properties(security.serve_refuses_public_address_without_token PROPERTIES
                     ENVIRONMENT "PRIME_TOKEN="
                     PASS_REGULAR_EXPRESSION "without an access token.*--new-token.*--token TOKEN.*PRIME_TOKEN"
                     TIMEOUT 60)
