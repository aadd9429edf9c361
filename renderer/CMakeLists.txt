# prime_renderer: Figure values and their SVG and PNG (OSMesa) back ends; knows nothing of
# the engine. prime_figures: builds Figures from scenes and candidate sets.

# Figure text is DejaVu Sans (Debian: fonts-dejavu-core), found now rather than at run
# time so that a machine without it fails here with a clear message, not mid-figure.
set(PRIME_FIGURE_FONT "" CACHE FILEPATH "DejaVu Sans TrueType file for figure text (empty: search)")
if(NOT PRIME_FIGURE_FONT)
  find_program(PRIME_FC_MATCH fc-match)
  if(PRIME_FC_MATCH)
    execute_process(COMMAND ${PRIME_FC_MATCH} -f "%{file}" "DejaVu Sans:style=Book"
                    OUTPUT_VARIABLE fc_font OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    # fontconfig answers with its nearest match even when DejaVu is absent: keep only DejaVu.
    if(fc_font MATCHES "DejaVuSans\\.ttf$" AND EXISTS "${fc_font}")
      set(found_font "${fc_font}")
    endif()
  endif()
  if(NOT found_font AND EXISTS /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf)
    set(found_font /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf)
  endif()
  if(NOT found_font)
    message(FATAL_ERROR "Figure text needs the DejaVu Sans font (DejaVuSans.ttf), found neither through "
                        "fontconfig (fc-match 'DejaVu Sans') nor at /usr/share/fonts/truetype/dejavu/. "
                        "Install it (Debian/Ubuntu: apt-get install fonts-dejavu-core) or pass "
                        "-DPRIME_FIGURE_FONT=/path/to/DejaVuSans.ttf.")
  endif()
  set(PRIME_FIGURE_FONT "${found_font}" CACHE FILEPATH "DejaVu Sans TrueType file for figure text (empty: search)" FORCE)
elseif(NOT EXISTS "${PRIME_FIGURE_FONT}")
  message(FATAL_ERROR "PRIME_FIGURE_FONT=${PRIME_FIGURE_FONT}: no such file (figure text needs DejaVuSans.ttf)")
endif()
message(STATUS "Figure font: ${PRIME_FIGURE_FONT}")

# The style table lives where the page can fetch it; the back ends compile it in.
set(style_json ${PROJECT_SOURCE_DIR}/static/figure_style.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${style_json})
file(READ ${style_json} PRIME_FIGURE_STYLE_JSON)
configure_file(figure_style_json.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/figure_style_json.cpp @ONLY)

add_library(prime_renderer STATIC figure.cpp chart.cpp svg.cpp tessellation.cpp text_font.cpp png_renderer.cpp
                                  figure_style.cpp ${CMAKE_CURRENT_BINARY_DIR}/figure_style_json.cpp)
target_include_directories(prime_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(prime_renderer PRIVATE PRIME_FIGURE_FONT="${PRIME_FIGURE_FONT}")
target_link_libraries(prime_renderer PRIVATE PkgConfig::OSMESA PNG::PNG Freetype::Freetype nlohmann_json::nlohmann_json)

add_library(prime_figures STATIC figure_builder.cpp)
target_link_libraries(prime_figures PUBLIC prime_renderer prime_engine)
