# End-to-end tests of the drumseg program on tiny scenes (seconds each).
foreach(name restart kill_resume kill_stress threads bad_input contacts report continuum_solve export_state)
  add_test(NAME e2e_${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${name}.sh $<TARGET_FILE:drumseg> ${CMAKE_SOURCE_DIR})
  set_tests_properties(e2e_${name} PROPERTIES TIMEOUT 300)
endforeach()
