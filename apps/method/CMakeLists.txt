# choreo_method: the two-stage method as a library (see method.h) — what the `choreo` commands run
# and what tests/method checks piece by piece.
file(GLOB METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(choreo_method STATIC ${METHOD_SOURCES})
target_include_directories(choreo_method PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_method PUBLIC choreo_nn choreo_audio choreo_motion)
# GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels for the ridge fit's
# double-precision products (after inlining, where a #pragma in the source no longer reaches).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/root_ridge.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
# The fit is dense linear algebra in Eigen, which at -O0 (CI's sanitizer build) runs two orders of
# magnitude slower: it takes the numeric libraries' flags (see the top-level CMakeLists.txt).
if(CHOREO_NUMERIC_OPT)
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/root_ridge.cpp APPEND PROPERTY COMPILE_OPTIONS ${CHOREO_NUMERIC_OPT})
endif()
