# core: tensors, autograd, ops, optimizers, RNG, checkpoints. Knows nothing about music or dance.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(CORE_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json)
if(CHOREO_OPENMP)
  list(APPEND CORE_LIBS OpenMP::OpenMP_CXX)
endif()
choreo_variant_library(choreo_core SOURCES ${CORE_SOURCES} PUBLIC_LIBS ${CORE_LIBS})
if(CHOREO_NUMERIC_OPT)  # see the top-level CMakeLists.txt
  target_compile_options(choreo_core PRIVATE ${CHOREO_NUMERIC_OPT})
  target_compile_options(choreo_core64 PRIVATE ${CHOREO_NUMERIC_OPT})
endif()
