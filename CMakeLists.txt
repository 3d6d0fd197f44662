# choreo — music to dance (ChoreoNet, Ye et al. 2020) on a small reverse-mode autograd of its own.
cmake_minimum_required(VERSION 3.18)
project(choreo LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CHOREO_ARCH "native" CACHE STRING "CPU target: native (AVX-512 here), avx2 (AVX2+FMA) or portable (x86-64 baseline)")
set_property(CACHE CHOREO_ARCH PROPERTY STRINGS native avx2 portable)
option(CHOREO_OPENMP "Use OpenMP threads" ON)
option(CHOREO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CHOREO_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(CHOREO_TESTS "Build the tests" ON)
# A sanitizer build may compile at -O0 (about half the compile time of -O1) but for the libraries
# whose loops the tests run millions of times — the engine, the audio front-end, the motion code:
# CHOREO_NUMERIC_OPT (CI: -O1) applies to those alone.
set(CHOREO_NUMERIC_OPT "" CACHE STRING "Extra compile flags for core, audio and motion (CI's -O0 sanitizer build: -O1)")

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(CHOREO_ARCH STREQUAL "native")
  add_compile_options(-march=native)
elseif(CHOREO_ARCH STREQUAL "avx2")
  add_compile_options(-mavx2 -mfma)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# No code reads errno after a math call; without this flag std::sqrt keeps a scalar errno branch and
# loops that take square roots (the geodesic loss, normalisations) cannot be vectorised. IEEE results
# are unchanged (sqrt is correctly rounded either way).
add_compile_options(-fno-math-errno)
# Eigen must never thread on its own: our kernels split work by output, deterministically.
add_compile_definitions(EIGEN_DONT_PARALLELIZE)
if(CHOREO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CHOREO_FUZZ)
    # One sanitizer build serves the unit tests and the fuzzers (CI): every object carries the
    # fuzzer's coverage counters, and the fuzz targets link the project's own libraries.
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(kissfft CONFIG REQUIRED COMPONENTS SHARED float)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile>=1.1)
# libsndfile's own MP3 decoder, called directly for its stereo-to-mono mixdown (audio/decode.cpp).
pkg_check_modules(MPG123 REQUIRED IMPORTED_TARGET libmpg123>=1.25)
if(CHOREO_OPENMP)
  find_package(OpenMP REQUIRED)
endif()

# Where the real data sits (../shared/data beside the repo); tests that need it fail loudly when absent.
set(CHOREO_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real-data folder")

# choreo_variant_library(NAME SOURCES... DEPS ...) builds NAME (float) and NAME64 (double, for
# finite-difference gradient checks) from the same sources; DEPS are variant libraries too.
function(choreo_variant_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PUBLIC_LIBS" ${ARGN})
  foreach(variant "" "64")
    if(NOT A_SOURCES)  # an area with no sources yet still links
      add_library(${name}${variant} INTERFACE)
      target_include_directories(${name}${variant} INTERFACE ${CMAKE_SOURCE_DIR})
      foreach(dep ${A_DEPS})
        target_link_libraries(${name}${variant} INTERFACE ${dep}${variant})
      endforeach()
      continue()
    endif()
    add_library(${name}${variant} STATIC ${A_SOURCES})
    target_include_directories(${name}${variant} PUBLIC ${CMAKE_SOURCE_DIR})
    if(variant STREQUAL "64")
      target_compile_definitions(${name}${variant} PUBLIC CHOREO_REAL=double)
    endif()
    foreach(dep ${A_DEPS})
      target_link_libraries(${name}${variant} PUBLIC ${dep}${variant})
    endforeach()
    target_link_libraries(${name}${variant} PUBLIC ${A_PUBLIC_LIBS})
  endforeach()
endfunction()

add_subdirectory(core)
add_subdirectory(nn)
add_subdirectory(audio)
add_subdirectory(motion)
add_subdirectory(apps)
add_subdirectory(benchmarks)
if(CHOREO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
