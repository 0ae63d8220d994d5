# agents/: controllers that drive agents from a read-only WorldView. agents/imap and
# agents/sampp (LibTorch) are separate libraries that register themselves with the registry.
imapsim_library(imapsim_agents
  SOURCES registry.cc log_replay.cc constant_velocity.cc idm.cc hard_brake.cc
  PUBLIC_DEPS imapsim_env_core)

# A cache list, so that a build can leave out a half-written sub-library: -DIMAPSIM_AGENTS_SUBDIRS=
set(IMAPSIM_AGENTS_SUBDIRS "imap;sampp" CACHE STRING "agents/ sub-libraries to build when present")
foreach(dir ${IMAPSIM_AGENTS_SUBDIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
