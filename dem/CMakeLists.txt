file(GLOB DRUMSEG_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(drumseg_dem ${DRUMSEG_DEM_SOURCES})
target_include_directories(drumseg_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_dem PUBLIC drumseg_fields OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
target_compile_definitions(drumseg_dem PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}"
  DRUMSEG_VERSION="${PROJECT_VERSION}")
# The engine's force loop must vectorise at -O2: GCC 12's -O2 cost model ("very cheap") refuses
# its gathers even under `omp simd`, so the engine alone uses the dynamic model.
set_source_files_properties(engine.cpp PROPERTIES COMPILE_OPTIONS -fvect-cost-model=dynamic)
