# annulus_engine: the physics and the reduced-order model. No gRPC, protobuf or Prometheus here.
file(GLOB_RECURSE ANNULUS_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(annulus_engine STATIC ${ANNULUS_ENGINE_SOURCES})
add_library(annulus::engine ALIAS annulus_engine)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/annulus/version.hpp @ONLY)
target_include_directories(annulus_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(annulus_engine
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE annulus_warnings yaml-cpp nlohmann_json::nlohmann_json SuiteSparse::cholmod)
if(OpenMP_CXX_FOUND)
  target_link_libraries(annulus_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
