file(GLOB DRUMSEG_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(drumseg_dem ${DRUMSEG_DEM_SOURCES})
target_include_directories(drumseg_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_dem PUBLIC drumseg_fields OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
target_compile_definitions(drumseg_dem PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}"
  DRUMSEG_VERSION="${PROJECT_VERSION}")
# No trapping floating point, on the whole target: the engine never enables FP traps, and where GCC
# must keep them it cannot if-convert the wall loop's divisions and square roots without AVX-512's
# masks, so on AVX2 that loop stays scalar. The values are the same.
target_compile_options(drumseg_dem PRIVATE -fno-trapping-math)
# No contraction into fused multiply-adds in the engine: the per-grain loops are cut at thread
# boundaries, and a grain that falls in a vector body with one thread and in a scalar remainder with
# two would round differently; without contraction both round alike, and runs stay bitwise equal
# for any thread count (and the contact law's scalar and vector instantiations agree). The engine's
# headers (contact_law, walls, integrator) are compiled in these files. The target's other
# files (the contact table, filling, observers, run files) contract today (GCC's default for C++),
# and turning it off there changes run files by rounding: that is a change of results, not of
# structure (docs/ARCHITECTURE.md).
# The force loop must vectorise at -O2: GCC 12's -O2 cost model ("very cheap") refuses its gathers
# even under `omp simd`, so the engine uses the dynamic model.
set_source_files_properties(engine.cpp neighbour_list.cpp block_plan.cpp sweep.cpp pair_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "-fvect-cost-model=dynamic;-ffp-contract=off")
