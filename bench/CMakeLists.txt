# Speed-vs-accuracy benchmark of the continuum integrators (bench/results/README.md says how to run it).
add_executable(continuum_speed continuum_speed.cpp)
target_link_libraries(continuum_speed PRIVATE drumseg_continuum PkgConfig::PLPLOT)
