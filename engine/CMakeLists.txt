# annulus_engine: the physics and the reduced-order model. No gRPC, protobuf or Prometheus here.
file(GLOB_RECURSE ANNULUS_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The MPI strip communicator is the one file that includes <mpi.h>: only with MPI.
list(FILTER ANNULUS_ENGINE_SOURCES EXCLUDE REGEX "/strip_comm_mpi\\.cpp$")
add_library(annulus_engine STATIC ${ANNULUS_ENGINE_SOURCES})
add_library(annulus::engine ALIAS annulus_engine)
# The GP query kernel has an AVX2+FMA build, selected at run time when the CPU has both
# (engine/src/rom/gp_query.hpp); elsewhere it compiles to the portable kernel.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" ANNULUS_CXX_HAS_AVX2)
if(ANNULUS_CXX_HAS_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/rom/gp_query_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=fast;-fno-math-errno;-fno-trapping-math")
endif()
# Both builds: sqrt without errno and a select without traps, or the kernel loop stays scalar.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/rom/gp_query_portable.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# The commit, regenerated at every build (rewritten only when it changes).
set(ANNULUS_GIT_COMMIT_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/git_commit.cpp)
add_custom_target(annulus_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${ANNULUS_GIT_COMMIT_SOURCE}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${ANNULUS_GIT_COMMIT_SOURCE}
  COMMENT "annulus: git commit" VERBATIM)
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${ANNULUS_GIT_COMMIT_SOURCE}
  -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake)
target_sources(annulus_engine PRIVATE ${ANNULUS_GIT_COMMIT_SOURCE})
add_dependencies(annulus_engine annulus_git_commit)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/annulus/version.hpp @ONLY)
target_include_directories(annulus_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(annulus_engine
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE $<BUILD_INTERFACE:annulus_warnings> yaml-cpp nlohmann_json::nlohmann_json SuiteSparse::cholmod
          OpenSSL::Crypto pugixml::pugixml)
target_include_directories(annulus_engine SYSTEM PRIVATE ${LBFGSPP_INCLUDE_DIR})
if(OpenMP_CXX_FOUND)
  target_link_libraries(annulus_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
if(ANNULUS_ENGINE_MPI)
  target_sources(annulus_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/coupling/strip_comm_mpi.cpp)
  target_compile_definitions(annulus_engine PRIVATE ANNULUS_WITH_MPI=1)
  target_link_libraries(annulus_engine PRIVATE MPI::MPI_CXX)
  set(ANNULUS_CONFIG_FIND_MPI "find_dependency(MPI COMPONENTS CXX)")
else()
  set(ANNULUS_CONFIG_FIND_MPI "# built without MPI")
endif()

# Install: headers, the library and a CMake package so that rig software can
# find_package(annulus) and link annulus::engine in-process (no gRPC needed).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(annulus_engine PROPERTIES EXPORT_NAME engine)
install(TARGETS annulus_engine EXPORT annulusTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/annulus DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/annulus/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/annulus)
install(EXPORT annulusTargets NAMESPACE annulus:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/annulus)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/annulusConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/annulusConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/annulus)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/annulusConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/annulusConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/annulusConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparse.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/annulus)
