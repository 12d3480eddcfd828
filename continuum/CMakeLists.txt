file(GLOB DRUMSEG_CONTINUUM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(drumseg_continuum ${DRUMSEG_CONTINUUM_SOURCES})
target_include_directories(drumseg_continuum PUBLIC ${CMAKE_SOURCE_DIR})
# cvodes is a superset of cvode (CVode* symbols); linking both would define them twice.
target_link_libraries(drumseg_continuum PUBLIC drumseg_fields tomlplusplus::tomlplusplus
  SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared)
target_compile_definitions(drumseg_continuum PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}"
  DRUMSEG_VERSION="${PROJECT_VERSION}")
