# apps: the one `choreo` binary — its subcommands (cmd_*.cpp: argument parsing and output), the
# argument parser and the dance page; the method itself is the choreo_method library in method/.
add_subdirectory(method)
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(choreo ${APP_SOURCES})
target_link_libraries(choreo PRIVATE choreo_method choreo_bench)
set_target_properties(choreo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
