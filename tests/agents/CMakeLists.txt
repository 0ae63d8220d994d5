imapsim_test(agents_test
  SOURCES registry_test.cc log_replay_test.cc constant_velocity_test.cc idm_test.cc hard_brake_test.cc
  DEPS imapsim_agents)

# Tests of the agents/ sub-libraries, built with them (see IMAPSIM_AGENTS_SUBDIRS in agents/).
foreach(dir ${IMAPSIM_AGENTS_SUBDIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# IDM on real WOMD scenes needs the JSON loader.
if(TARGET imapsim_io)
  imapsim_test(agents_womd_test
    SOURCES idm_womd_test.cc
    DEPS imapsim_agents imapsim_io)
endif()
