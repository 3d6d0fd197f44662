# audio: decoding, resampling, STFT, onsets, beats, chroma. Depends on core only.
file(GLOB AUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT AUDIO_SOURCES)
  add_library(choreo_audio INTERFACE)
  target_include_directories(choreo_audio INTERFACE ${CMAKE_SOURCE_DIR})
  target_link_libraries(choreo_audio INTERFACE choreo_core PkgConfig::SNDFILE PkgConfig::MPG123 kissfft::kissfft-float)
  return()
endif()
add_library(choreo_audio STATIC ${AUDIO_SOURCES})
target_include_directories(choreo_audio PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(choreo_audio PUBLIC choreo_core PkgConfig::SNDFILE PkgConfig::MPG123 kissfft::kissfft-float)
if(CHOREO_NUMERIC_OPT)  # see the top-level CMakeLists.txt
  target_compile_options(choreo_audio PRIVATE ${CHOREO_NUMERIC_OPT})
endif()
