# End-to-end tests of the drumseg program on tiny scenes (seconds each).
foreach(name restart restart_spring kill_resume kill_stress threads backends bad_input contacts report continuum_solve fit_select export_state initial_wall reproduce paraview ensemble stop_settling validate)
  add_test(NAME e2e_${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${name}.sh $<TARGET_FILE:drumseg> ${CMAKE_SOURCE_DIR})
  set_tests_properties(e2e_${name} PROPERTIES TIMEOUT 300)
endforeach()
# The slab backend's ranks (mpirun), where the build has MPI.
if(DRUMSEG_HAVE_MPI)
  add_test(NAME e2e_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi.sh $<TARGET_FILE:drumseg> ${CMAKE_SOURCE_DIR})
  set_tests_properties(e2e_mpi PROPERTIES TIMEOUT 300)
endif()
# Skipped (77) where pvpython is missing, except under CI, where it fails.
set_tests_properties(e2e_paraview PROPERTIES SKIP_RETURN_CODE 77)

# A fit record made from a model file, standing in for `drumseg fit` in predict and compare.
add_executable(drumseg_fit_fixture fit_fixture.cpp)
target_link_libraries(drumseg_fit_fixture PRIVATE drumseg_coupling)
add_test(NAME e2e_predict_compare
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predict_compare.sh $<TARGET_FILE:drumseg> ${CMAKE_SOURCE_DIR}
          $<TARGET_FILE:drumseg_fit_fixture>)
set_tests_properties(e2e_predict_compare PROPERTIES TIMEOUT 300)

# The whole demo on a reduced setting (475 grains, 1 rotation, a prediction to 100): ~10 s on 2 cores.
add_test(NAME e2e_demo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo.sh $<TARGET_FILE:drumseg> ${CMAKE_SOURCE_DIR})
set_tests_properties(e2e_demo PROPERTIES TIMEOUT 300)
