file(GLOB DRUMSEG_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(drumseg_coupling ${DRUMSEG_COUPLING_SOURCES})
target_include_directories(drumseg_coupling PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(drumseg_coupling PUBLIC drumseg_continuum drumseg_fields Eigen3::Eigen)
