# choreo_method: the two-stage method as a library (see method.h) — what the `choreo` commands run
# and what tests/method checks piece by piece.
file(GLOB METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(choreo_method STATIC ${METHOD_SOURCES})
target_include_directories(choreo_method PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_method PUBLIC choreo_nn choreo_audio choreo_motion)
# GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels for the ridge fit's
# double-precision products (after inlining, where a #pragma in the source no longer reaches).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/root_ridge.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
