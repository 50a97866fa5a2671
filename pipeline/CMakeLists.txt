find_package(PkgConfig REQUIRED)
# PLplot's CMake package references bindings Debian ships separately; its pkg-config file is
# complete.
pkg_check_modules(PLPLOTCXX REQUIRED IMPORTED_TARGET plplot-c++)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# report.html inlines three.js, which scripts/install-deps.sh installs (npm ci of tools/report,
# pinned with its integrity hash) into .cache/npm: the build downloads nothing. The UMD build
# (global THREE) is inlined; three.js dropped it after r160, hence the pin to 0.160.
find_file(HURDLE_THREE_JS three.min.js
  PATHS ${PROJECT_SOURCE_DIR}/.cache/npm/node_modules/three/build NO_DEFAULT_PATH NO_CACHE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/tools/report/package-lock.json report_page.html)

# Raw-string literals of at most 16 kB each, one per line, into VAR.
function(hurdle_embed_chunks var path)
  file(SIZE ${path} size)
  set(out "")
  set(offset 0)
  while(offset LESS size)
    file(READ ${path} chunk OFFSET ${offset} LIMIT 16000)
    # CMake 3.25's file(READ ... LIMIT) appends a newline to a chunk that ends inside a line:
    # keep exactly the bytes asked for.
    math(EXPR expected "${size} - ${offset}")
    if(expected GREATER 16000)
      set(expected 16000)
    endif()
    string(LENGTH "${chunk}" got)
    if(got GREATER expected)
      string(SUBSTRING "${chunk}" 0 ${expected} chunk)
    endif()
    string(FIND "${chunk}" ")hurdle_embed\"" clash)
    if(NOT clash EQUAL -1)
      message(FATAL_ERROR "${path} contains the raw-string delimiter )hurdle_embed\"")
    endif()
    string(APPEND out "    R\"hurdle_embed(${chunk})hurdle_embed\",\n")
    math(EXPR offset "${offset} + 16000")
  endwhile()
  set(${var} "${out}" PARENT_SCOPE)
endfunction()

hurdle_embed_chunks(HURDLE_PAGE_CHUNKS ${CMAKE_CURRENT_SOURCE_DIR}/report_page.html)
if(HURDLE_THREE_JS)
  file(READ ${PROJECT_SOURCE_DIR}/.cache/npm/node_modules/three/package.json three_package)
  string(JSON HURDLE_THREE_VERSION GET "${three_package}" version)
  set(HURDLE_THREE_JS_SOURCE "three@${HURDLE_THREE_VERSION}, build/three.min.js")
  hurdle_embed_chunks(HURDLE_THREE_CHUNKS ${HURDLE_THREE_JS})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HURDLE_THREE_JS})
  message(STATUS "report.html: three.js ${HURDLE_THREE_VERSION} inlined from ${HURDLE_THREE_JS}")
else()
  set(HURDLE_THREE_VERSION "")
  set(HURDLE_THREE_JS_SOURCE "not found")
  set(HURDLE_THREE_CHUNKS "")
  message(WARNING "report.html without 3D view: three.js not found in "
    "${PROJECT_SOURCE_DIR}/.cache/npm/node_modules/three/build/three.min.js. "
    "Run scripts/install-deps.sh (npm ci of tools/report into .cache/npm), then cmake again.")
endif()
configure_file(report_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp @ONLY)

hurdle_add_module(pipeline
  obstacle_models.cpp
  figures.cpp
  evaluation.cpp
  ground_truth.cpp
  report_html.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  closed_loop.cpp
)
target_compile_definitions(hurdle_pipeline PRIVATE HURDLE_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(hurdle_pipeline
  PUBLIC hurdle::geometry hurdle::datasets hurdle::walking hurdle::perception
  PRIVATE PkgConfig::PLPLOTCXX TBB::tbb nlohmann_json::nlohmann_json)
