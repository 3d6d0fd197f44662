# libFuzzer + AddressSanitizer + UBSan targets, one per parser (configure with -DCHOREO_FUZZ=ON
# -DCMAKE_CXX_COMPILER=clang++; scripts/fuzz.sh does it all). The parsers' sources are compiled
# here, instrumented, into small static libraries by area, and only the sources a parser needs are
# listed: the fuzz build stays small, and each target links just the objects it uses.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHOREO_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(S ${CMAKE_SOURCE_DIR})
# Line tables only: a stack trace needs no more. CHOREO_FUZZ_OPT trades build time for speed:
# scripts/fuzz.sh builds -O0 for CI's brief run (the JSON-heavy sources compile in half the time)
# and -O1 for long runs (several times the executions per second).
set(CHOREO_FUZZ_OPT "-O1" CACHE STRING "Optimisation of the fuzz build (-O0 or -O1)")
set(FUZZ_COMPILE ${CHOREO_FUZZ_OPT} -gline-tables-only -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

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

if(CHOREO_SANITIZE)
  # The sanitizer build (CHOREO_SANITIZE, as CI configures it): the libraries are already
  # instrumented for the fuzzer (top-level CMakeLists.txt), so the targets link them as they are.
  set(FUZZ_COMPILE "")
  set(CORE_LIB choreo_nn)  # the checkpoint format lives in nn
  set(NN_LIB choreo_method)
  set(MOTION_LIB choreo_motion)
  set(AUDIO_LIB choreo_audio)
  set(METHOD_LIB choreo_method)
else()
  # By area, in dependency order; a target links only the objects it uses. Tensors, files and
  # checkpoints are light; only the two weights formats need the ops and layers (their models are
  # built before their parameters load).
  set(C ${S}/core)
  choreo_fuzz_lib(fuzz_core_lib ${C}/alloc.cpp ${C}/autograd.cpp ${C}/tensor.cpp ${C}/io.cpp ${C}/safetensors.cpp
                  ${C}/rng.cpp ${C}/optim.cpp ${C}/json_fields.cpp ${S}/nn/module.cpp ${S}/nn/checkpoint.cpp)
  file(GLOB FUZZ_OPS_SOURCES ${C}/ops_*.cpp ${C}/kernels_*.cpp)
  file(GLOB FUZZ_NN_SOURCES ${S}/nn/*.cpp)
  list(REMOVE_ITEM FUZZ_NN_SOURCES ${S}/nn/module.cpp ${S}/nn/checkpoint.cpp)
  choreo_fuzz_lib(fuzz_nn_lib ${FUZZ_OPS_SOURCES} ${FUZZ_NN_SOURCES} ${S}/apps/method/stage1_weights.cpp
                  ${S}/apps/method/stage2_weights.cpp ${S}/apps/method/weights_check.cpp)
  choreo_fuzz_lib(fuzz_motion_lib ${S}/motion/c3d.cpp ${S}/motion/markers.cpp ${S}/motion/bvh_read.cpp
                  ${S}/motion/bvh_write.cpp ${S}/motion/quat.cpp ${S}/motion/skeleton.cpp ${S}/motion/motion_pack.cpp
                  ${S}/motion/movement_intervals.cpp ${S}/motion/cau_list.cpp ${S}/motion/kinematic_beats.cpp)
  target_link_libraries(fuzz_motion_lib PUBLIC fuzz_core_lib)
  choreo_fuzz_lib(fuzz_audio_lib ${S}/audio/decode.cpp ${S}/audio/resample.cpp ${S}/audio/kaiser.cpp ${S}/audio/times_io.cpp)
  target_link_libraries(fuzz_audio_lib PUBLIC fuzz_core_lib PkgConfig::SNDFILE)
  choreo_fuzz_lib(fuzz_method_lib ${S}/apps/method/choreography.cpp ${S}/apps/method/song_cache.cpp)
  target_link_libraries(fuzz_method_lib PUBLIC fuzz_motion_lib fuzz_core_lib)
  target_link_libraries(fuzz_nn_lib PUBLIC fuzz_method_lib)
  set(CORE_LIB fuzz_core_lib)
  set(NN_LIB fuzz_nn_lib)
  set(MOTION_LIB fuzz_motion_lib)
  set(AUDIO_LIB fuzz_audio_lib)
  set(METHOD_LIB fuzz_method_lib)
endif()

choreo_fuzzer(fuzz_c3d fuzz_c3d.cpp ${MOTION_LIB})
choreo_fuzzer(fuzz_bvh fuzz_bvh.cpp ${MOTION_LIB})
choreo_fuzzer(fuzz_safetensors fuzz_safetensors.cpp ${CORE_LIB})
choreo_fuzzer(fuzz_checkpoint fuzz_checkpoint.cpp ${CORE_LIB})
choreo_fuzzer(fuzz_stage1_weights fuzz_stage1_weights.cpp ${NN_LIB})
choreo_fuzzer(fuzz_stage2_weights fuzz_stage2_weights.cpp ${NN_LIB})
choreo_fuzzer(fuzz_motion_pack fuzz_motion_pack.cpp ${MOTION_LIB})
choreo_fuzzer(fuzz_choreography fuzz_choreography.cpp ${METHOD_LIB})
choreo_fuzzer(fuzz_intervals_cau fuzz_intervals_cau.cpp ${MOTION_LIB})
choreo_fuzzer(fuzz_intervals_corpus fuzz_intervals_corpus.cpp ${METHOD_LIB})
choreo_fuzzer(fuzz_times fuzz_times.cpp ${AUDIO_LIB})
choreo_fuzzer(fuzz_cau_list fuzz_cau_list.cpp ${MOTION_LIB})
choreo_fuzzer(fuzz_audio fuzz_audio.cpp ${AUDIO_LIB})
choreo_fuzzer(fuzz_feature_cache fuzz_feature_cache.cpp ${METHOD_LIB})

# Writes the small synthetic seed corpora (fuzz_seeds DIR: one folder per target), from the
# project's own writers.
add_executable(fuzz_seeds make_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE ${NN_LIB} ${MOTION_LIB} ${AUDIO_LIB} ${METHOD_LIB})
target_compile_options(fuzz_seeds PRIVATE ${FUZZ_COMPILE})
target_link_options(fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
