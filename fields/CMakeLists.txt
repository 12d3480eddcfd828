add_library(drumseg_fields
  h5.cpp
  metrics.cpp
)
target_include_directories(drumseg_fields PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_fields PUBLIC HDF5::HDF5)
