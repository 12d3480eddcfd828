include(GoogleTest)

# One test program per layer; each layer's tests live in tests/<layer>/.
foreach(layer fields dem continuum coupling)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(sources AND TARGET drumseg_${layer})
    add_executable(test_${layer} ${sources})
    target_link_libraries(test_${layer} PRIVATE drumseg_${layer} GTest::gtest_main)
    target_compile_definitions(test_${layer} PRIVATE
      DRUMSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DRUMSEG_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()
