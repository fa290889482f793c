cmake_minimum_required(VERSION 3.25)
project(annulus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ANNULUS_WERROR "Treat warnings as errors" OFF)
option(ANNULUS_BUILD_SERVICE "Build the gRPC service and the proto library" ON)
option(ANNULUS_BUILD_TESTS "Build tests" ON)
option(ANNULUS_BUILD_BENCH "Build benchmarks (tests/bench)" ON)
option(ANNULUS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ANNULUS_WITH_MPI "Let `mpirun -np K annulus simulate` share the fluid strips over MPI ranks (when MPI is found)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

add_library(annulus_warnings INTERFACE)
target_compile_options(annulus_warnings INTERFACE -Wall -Wextra)
if(ANNULUS_WERROR)
  target_compile_options(annulus_warnings INTERFACE -Werror)
endif()
if(ANNULUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
# pugixml (Debian libpugixml-dev) reads WITSML logs: its CMake package, else the library itself.
find_package(pugixml CONFIG QUIET)
if(NOT TARGET pugixml::pugixml)
  find_library(ANNULUS_PUGIXML_LIBRARY pugixml REQUIRED)
  find_path(ANNULUS_PUGIXML_INCLUDE pugixml.hpp REQUIRED)
  add_library(pugixml::pugixml UNKNOWN IMPORTED)
  set_target_properties(pugixml::pugixml PROPERTIES IMPORTED_LOCATION ${ANNULUS_PUGIXML_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${ANNULUS_PUGIXML_INCLUDE})
endif()
find_package(OpenMP)
# SHA-256 of the model artifact's checksum (libssl-dev) and the GP's L-BFGS (liblbfgspp-dev, header
# only, no CMake package of its own).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_path(LBFGSPP_INCLUDE_DIR NAMES LBFGS.h REQUIRED)
# MPI (OpenMPI on Debian: libopenmpi-dev openmpi-bin) is optional: without it the build is serial.
set(ANNULUS_ENGINE_MPI OFF)
if(ANNULUS_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; no deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(ANNULUS_ENGINE_MPI ON)
  else()
    message(STATUS "MPI not found: the coupled solver's strips run in one process only")
  endif()
endif()
message(STATUS "annulus: MPI strips ${ANNULUS_ENGINE_MPI}")
include(FindSuiteSparse)

# The git commit (model provenance, --version) is read at build time: engine/CMakeLists.txt.

add_subdirectory(engine)
if(ANNULUS_BUILD_SERVICE)
  add_subdirectory(proto)
endif()
add_subdirectory(service)

if(ANNULUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
