# prime_engine: the pure engine (geometry, map, scene, params, synth...): no files, sockets,
# GL or HTTP. prime_io: readers and writers for dataset formats, on top of it.
file(GLOB_RECURSE PRIME_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/map/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/params/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/estimation/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/generator/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/baselines/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/synth/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/evaluator/*.cpp)
# The torch parts (files named *torch*: the evaluator's network, the learned regressor
# baseline) form prime_evaluator below, so the engine itself builds and links without libtorch.
list(FILTER PRIME_ENGINE_SOURCES EXCLUDE REGEX "/(evaluator|baselines)/[^/]*torch[^/]*\\.cpp$")
add_library(prime_engine STATIC ${PRIME_ENGINE_SOURCES})
target_include_directories(prime_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prime_engine PUBLIC Eigen3::Eigen)

file(GLOB_RECURSE PRIME_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(prime_io STATIC ${PRIME_IO_SOURCES})
target_link_libraries(prime_io PUBLIC prime_engine pugixml::pugixml PRIVATE nlohmann_json::nlohmann_json PkgConfig::SNAPPY PkgConfig::GEOGRAPHICLIB)
if(ZSTD_FOUND)
  target_link_libraries(prime_io PRIVATE PkgConfig::ZSTD)
  target_compile_definitions(prime_io PRIVATE PRIME_HAVE_ZSTD=1)
endif()

# prime_evaluator: PRIME's learned evaluator E (network, training, model files) and the
# learned regressor baseline, on libtorch.
file(GLOB PRIME_EVALUATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/evaluator/*torch*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/baselines/*torch*.cpp)
add_library(prime_evaluator STATIC ${PRIME_EVALUATOR_SOURCES})
target_link_libraries(prime_evaluator PUBLIC prime_engine PRIVATE torch nlohmann_json::nlohmann_json)
