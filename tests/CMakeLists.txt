# Tests: one Catch2 executable per area; every TEST_CASE is its own ctest entry (catch_discover_tests).
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(choreo_test_main STATIC support/catch_main.cpp support/shared_data.cpp)
target_link_libraries(choreo_test_main PUBLIC Catch2::Catch2)
target_include_directories(choreo_test_main PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(choreo_test_main PUBLIC
  CHOREO_SHARED_DATA="${CHOREO_SHARED_DATA}" CHOREO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CHOREO_BINARY="$<TARGET_FILE:choreo>")

# choreo_test(NAME DIR LIBS...) : all *.cpp in DIR -> executable NAME, discovered into ctest.
function(choreo_test name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE choreo_test_main ${ARGN})
  catch_discover_tests(${name} TEST_PREFIX "${dir}: " PROPERTIES TIMEOUT 900
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

choreo_test(test_core core choreo_op_cases choreo_core)
choreo_test(test_gradcheck gradcheck choreo_op_cases64 choreo_nn64 choreo_core64)
choreo_test(test_nn nn choreo_nn)
choreo_test(test_audio audio choreo_audio)
choreo_test(test_motion motion choreo_motion)
choreo_test(test_method method choreo_method)
choreo_test(test_apps apps choreo_method)
if(TARGET test_apps)
  add_dependencies(test_apps choreo)  # end-to-end tests run the built binary
endif()

if(CHOREO_FUZZ)
  add_subdirectory(fuzz)
endif()
