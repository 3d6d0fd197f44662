# libFuzzer + AddressSanitizer targets for the motion readers (configure with
# -DCHOREO_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++; scripts/fuzz.sh does it all). The reader sources
# are compiled into each target so libFuzzer's coverage instrumentation sees them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHOREO_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(M ${CMAKE_SOURCE_DIR}/motion)
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

function(choreo_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${FUZZ_FLAGS})
endfunction()

choreo_fuzzer(fuzz_c3d fuzz_c3d.cpp ${M}/c3d.cpp ${M}/markers.cpp)
choreo_fuzzer(fuzz_bvh fuzz_bvh.cpp ${M}/bvh_read.cpp ${M}/quat.cpp ${M}/skeleton.cpp)

# Writes the small synthetic seed corpora (no fuzzer instrumentation).
add_executable(fuzz_seeds make_seeds.cpp ${M}/markers.cpp ${M}/c3d.cpp ${M}/bvh_write.cpp ${M}/quat.cpp ${M}/skeleton.cpp ${CMAKE_SOURCE_DIR}/core/io.cpp)
target_include_directories(fuzz_seeds PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(fuzz_seeds PRIVATE Eigen3::Eigen)
