# nn: modules with PyTorch names/layouts/init, and the two ChoreoNet networks. Depends on core only.
file(GLOB NN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
choreo_variant_library(choreo_nn SOURCES ${NN_SOURCES} DEPS choreo_core)
