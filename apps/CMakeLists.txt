# The demo's scene is built into the program, so `drumseg demo` runs from any directory.
file(READ ${CMAKE_SOURCE_DIR}/examples/demo.toml DRUMSEG_DEMO_SCENE)
configure_file(demo_scene.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo_scene.hpp @ONLY)

# Every apps/*_command.cpp registers its subcommand itself (apps/commands.hpp).
file(GLOB DRUMSEG_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(drumseg main.cpp commands.cpp figures.cpp plot_kit.cpp report_figures.cpp report_text.cpp ${DRUMSEG_COMMANDS})
target_include_directories(drumseg PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(drumseg PRIVATE drumseg_dem drumseg_fields drumseg_continuum drumseg_coupling CLI11::CLI11 PkgConfig::PLPLOT)
target_compile_definitions(drumseg PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}"
  DRUMSEG_VERSION="${PROJECT_VERSION}")
# CLI11 is header-only: every command file parses it (precompiled once here) and compiles the
# parts it uses. Optimising those under the sanitizers took ~35 s a file, 40 % of the
# sanitized build; the command layer is argument parsing and file plumbing over the libraries,
# which keep -O2, so there it is built unoptimised.
target_precompile_headers(drumseg PRIVATE <CLI/CLI.hpp> <filesystem> <iostream> <memory> <sstream> <string> <vector>)
if(DRUMSEG_SANITIZE)
  target_compile_options(drumseg PRIVATE -O0)
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/demo.toml)
