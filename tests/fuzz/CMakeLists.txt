# libFuzzer + AddressSanitizer + UBSan targets, one per parser (configure with -DCHOREO_FUZZ=ON
# -DCMAKE_CXX_COMPILER=clang++; scripts/fuzz.sh does it all). The parsers' sources are compiled
# here, instrumented, into small static libraries by area, and only the sources a parser needs are
# listed: the fuzz build stays small, and each target links just the objects it uses.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHOREO_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(S ${CMAKE_SOURCE_DIR})
# -O1 and line tables only: the build is part of CI's time budget, and a stack trace needs no more.
set(FUZZ_COMPILE -O1 -gline-tables-only -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

function(choreo_fuzz_lib name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${S})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_options(${name} PRIVATE ${FUZZ_COMPILE})
endfunction()

# choreo_fuzzer(NAME SOURCE LIBS...)
function(choreo_fuzzer name src)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${FUZZ_COMPILE})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

choreo_fuzz_lib(fuzz_motion_lib ${S}/motion/c3d.cpp ${S}/motion/markers.cpp ${S}/motion/bvh_read.cpp
                ${S}/motion/bvh_write.cpp ${S}/motion/quat.cpp ${S}/motion/skeleton.cpp ${S}/core/io.cpp)

choreo_fuzzer(fuzz_c3d fuzz_c3d.cpp fuzz_motion_lib)
choreo_fuzzer(fuzz_bvh fuzz_bvh.cpp fuzz_motion_lib)

# Writes the small synthetic seed corpora (fuzz_seeds DIR: one folder per target), from the
# project's own writers.
add_executable(fuzz_seeds make_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE fuzz_motion_lib)
target_compile_options(fuzz_seeds PRIVATE ${FUZZ_COMPILE})
target_link_options(fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
