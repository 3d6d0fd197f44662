# benchmarks: the CPU hot loops, each validated against its reference before it is timed. An OBJECT
# library so every case file's static registration lands in the choreo binary.
#
# The op-case table (op_case*.cpp, see op_cases.h) is shared with the tests, so it is a library of its
# own, built in both precisions: choreo_op_cases (float: kernel and determinism checks, the benchmarks'
# validation) and choreo_op_cases64 (double: the gradient checks).
file(GLOB OP_CASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/op_case*.cpp)
choreo_variant_library(choreo_op_cases SOURCES ${OP_CASE_SOURCES} DEPS choreo_core)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM BENCH_SOURCES ${OP_CASE_SOURCES})
add_library(choreo_bench OBJECT ${BENCH_SOURCES})
target_include_directories(choreo_bench PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_bench PUBLIC choreo_nn choreo_core choreo_op_cases)
