# apps: the one `choreo` binary with its subcommands.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(choreo ${APP_SOURCES})
target_link_libraries(choreo PRIVATE choreo_nn choreo_audio choreo_motion choreo_bench)
set_target_properties(choreo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
