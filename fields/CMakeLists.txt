add_library(drumseg_fields
  h5.cpp
  metrics.cpp
  space_time.cpp
  run_fields.cpp
  segregation_series.cpp
  bands.cpp
  band_history.cpp
  coarsening.cpp
  radial_core.cpp
  grain_tracking.cpp
  windowing.cpp
  spectrum_1d.cpp
  spectrum_2d.cpp
  line_significance.cpp
  oscillation.cpp
  synthetic_run.cpp
  run_analysis.cpp
  xdmf.cpp
  slice_noise.cpp
  noise_floor.cpp
  oscillation_power.cpp
  counting_noise.cpp
  limit_cycle.cpp
)
target_include_directories(drumseg_fields PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_fields PUBLIC HDF5::HDF5 PkgConfig::FFTW3)
