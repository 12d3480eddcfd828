# Speed-vs-accuracy benchmark of the continuum integrators (bench/results/README.md says how to run it).
add_executable(continuum_speed continuum_speed.cpp)
target_link_libraries(continuum_speed PRIVATE drumseg_continuum PkgConfig::PLPLOT)

# The floor of the DEM design beside the engine (bench/results/README.md says how to run it).
add_executable(floor floor.cpp)
target_link_libraries(floor PRIVATE drumseg_dem OpenMP::OpenMP_CXX)
target_compile_definitions(floor PRIVATE DRUMSEG_GIT_COMMIT="${DRUMSEG_GIT_COMMIT}")

# Speed vs accuracy of the DEM time step (bench/dt_accuracy.sh runs it).
add_executable(dt_accuracy dt_accuracy.cpp)
target_link_libraries(dt_accuracy PRIVATE drumseg_dem)

# Line transfers and per-core rates between the machine's first two cores (bench/cores.sh runs it).
find_package(Threads REQUIRED)
add_executable(cores cores.cpp)
target_link_libraries(cores PRIVATE Threads::Threads)

# The oscillation test's detection probability at run C's noise (bench/results/README.md says how to run it).
add_executable(oscillation_power oscillation_power.cpp ${CMAKE_SOURCE_DIR}/apps/figures.cpp)
target_link_libraries(oscillation_power PRIVATE drumseg_fields PkgConfig::PLPLOT)

# Wall time of a Cahn-Hilliard fit with standard errors and profile intervals (bench/fit_speed.sh runs it).
add_executable(fit_speed fit_speed.cpp)
target_link_libraries(fit_speed PRIVATE drumseg_coupling)

# The AIC margin of `select` by parametric bootstrap (bench/results/README.md says how to run it).
add_executable(selection_margin selection_margin.cpp)
target_link_libraries(selection_margin PRIVATE drumseg_coupling)

# The oscillating example's period at saturation against the friction-contrast coupling (bench/results/README.md says how to run it).
add_executable(oscillation_period oscillation_period.cpp ${CMAKE_SOURCE_DIR}/apps/figures.cpp)
target_link_libraries(oscillation_period PRIVATE drumseg_continuum PkgConfig::PLPLOT)
target_compile_definitions(oscillation_period PRIVATE DRUMSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
