# Tests mirror the source folders. Each sub-folder's CMakeLists.txt registers its executables
# with imapsim_test() (cmake/ImapsimTargets.cmake).
add_library(imapsim_test_support STATIC support/test_data.cc support/scene_builder.cc)
target_include_directories(imapsim_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(imapsim_test_support PRIVATE IMAPSIM_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
target_link_libraries(imapsim_test_support PUBLIC GTest::gtest imapsim_env_core)

foreach(dir env env/io env/io/womd_tfrecord env/io/lyft_zarr env/io/commonroad env/collision env/sensors env/draw learning agents planners render apps)
  add_subdirectory(${dir})
endforeach()
