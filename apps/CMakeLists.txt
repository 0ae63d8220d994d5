add_executable(imapsim main.cc cmd_run.cc cmd_validate.cc)
target_include_directories(imapsim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(imapsim PRIVATE imapsim_env_core CLI11::CLI11)
imapsim_target_defaults(imapsim)
