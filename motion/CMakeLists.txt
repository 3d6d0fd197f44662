# motion: C3D, skeleton solve, BVH, CAU clip library, stitching, blending, metrics. Depends on core only.
file(GLOB MOTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT MOTION_SOURCES)
  add_library(choreo_motion INTERFACE)
  target_include_directories(choreo_motion INTERFACE ${CMAKE_SOURCE_DIR})
  target_link_libraries(choreo_motion INTERFACE choreo_core)
  return()
endif()
add_library(choreo_motion STATIC ${MOTION_SOURCES})
target_include_directories(choreo_motion PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_motion PUBLIC choreo_core)
# Where MotionPack::default_dir() finds the pack this repository ships (override: $CHOREO_PACK).
target_compile_definitions(choreo_motion PRIVATE CHOREO_DEFAULT_PACK="${CMAKE_SOURCE_DIR}/assets/pack")
if(CHOREO_NUMERIC_OPT)  # see the top-level CMakeLists.txt
  target_compile_options(choreo_motion PRIVATE ${CHOREO_NUMERIC_OPT})
endif()
