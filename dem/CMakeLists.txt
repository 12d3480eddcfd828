file(GLOB DRUMSEG_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The slab backend needs MPI; without it, dem/ranks.cpp is one rank and `--backend slab` is refused.
if(NOT DRUMSEG_HAVE_MPI)
  list(REMOVE_ITEM DRUMSEG_DEM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/slab_backend.cpp)
endif()
add_library(drumseg_dem ${DRUMSEG_DEM_SOURCES})
target_include_directories(drumseg_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_dem PUBLIC drumseg_fields OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
if(DRUMSEG_HAVE_MPI)
  target_link_libraries(drumseg_dem PUBLIC MPI::MPI_CXX)
  target_compile_definitions(drumseg_dem PUBLIC DRUMSEG_HAVE_MPI=1)
else()
  target_compile_definitions(drumseg_dem PUBLIC DRUMSEG_HAVE_MPI=0)
endif()
target_compile_definitions(drumseg_dem PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}"
  DRUMSEG_VERSION="${PROJECT_VERSION}")
# The floating-point flags that keep the engine bitwise, on the whole target. No trapping floating
# point: the engine never enables FP traps, and where GCC must keep them it cannot if-convert the wall
# loop's divisions and square roots without AVX-512's masks, so on AVX2 that loop stays scalar. No
# contraction into fused multiply-adds (GCC's default for C++ contracts, -march=native giving it FMA):
# the per-grain loops are cut at thread boundaries, and a grain that falls in a vector body with one
# thread and in a scalar remainder with two would round differently; without contraction both round
# alike, runs stay bitwise equal for any thread count, the contact law's scalar and vector
# instantiations agree, and every backend (docs/ARCHITECTURE.md) rounds as the others. On the whole
# target, so that the engine's headers round alike wherever they are compiled, and the contact table,
# the filling and the observers too (docs/ARCHITECTURE.md, "Floating point").
target_compile_options(drumseg_dem PRIVATE -fno-trapping-math -ffp-contract=off)
# The force loop must vectorise at -O2: GCC 12's -O2 cost model ("very cheap") refuses its gathers
# even under `omp simd`, so the engine uses the dynamic model.
set_source_files_properties(cpu_backend.cpp cell_grid.cpp neighbour_list.cpp block_plan.cpp sweep.cpp pair_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "-fvect-cost-model=dynamic")
