# benchmarks: the CPU hot loops, each validated against its reference before it is timed. An OBJECT
# library so every case file's static registration lands in the choreo binary.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(choreo_bench OBJECT ${BENCH_SOURCES})
target_include_directories(choreo_bench PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_bench PUBLIC choreo_nn choreo_core)
