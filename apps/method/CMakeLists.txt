# choreo_method: the two-stage method as a library (see method.h) — what the `choreo` commands run
# and what tests/method checks piece by piece.
file(GLOB METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(choreo_method STATIC ${METHOD_SOURCES})
target_include_directories(choreo_method PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_method PUBLIC choreo_nn choreo_audio choreo_motion)
