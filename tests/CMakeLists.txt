# One test executable per label folder; each gtest case is its own ctest test with that label.
find_package(GTest REQUIRED)
include(GoogleTest)

function(annulus_test_folder folder label timeout)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  set(exe annulus_${folder}_tests)
  add_executable(${exe} ${srcs})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine/src)
  target_link_libraries(${exe} PRIVATE annulus_engine annulus_warnings GTest::gtest GTest::gmock GTest::gtest_main
    nlohmann_json::nlohmann_json yaml-cpp)
  if(TARGET annulus_server)
    target_link_libraries(${exe} PRIVATE annulus_server)
  endif()
  if(TARGET annulus_jobs)
    target_link_libraries(${exe} PRIVATE annulus_jobs)
  endif()
  target_compile_definitions(${exe} PRIVATE
    ANNULUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANNULUS_CLI="$<TARGET_FILE:annulus>")
  if(ANNULUS_SANITIZE)
    # An installed sanitized engine needs its consumers linked with the same runtime.
    target_compile_definitions(${exe} PRIVATE ANNULUS_SANITIZED=1)
  endif()
  if(ANNULUS_ENGINE_MPI)
    # tests/integration/mpi_strips_test.cpp runs `annulus simulate` under this launcher.
    target_compile_definitions(${exe} PRIVATE ANNULUS_WITH_MPI=1 ANNULUS_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(${exe} annulus)
  # ctest -j runs test processes side by side, each with an OpenMP team as wide as the machine:
  # spin-waiting threads then wait on partners that are not scheduled (a 5 s hydrostatic tank
  # took 274 s in CI next to its twin). Waiting threads sleep instead.
  gtest_discover_tests(${exe}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS ${label} TIMEOUT ${timeout} ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
    DISCOVERY_TIMEOUT 60)
endfunction()

annulus_test_folder(unit unit 120)
annulus_test_folder(verification verification 600)
annulus_test_folder(integration integration 600)
annulus_test_folder(slow slow 7200)

if(ANNULUS_BUILD_BENCH)
  find_package(benchmark QUIET)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(benchmark_FOUND AND bench_srcs)
    foreach(src ${bench_srcs})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
      target_link_libraries(${name} PRIVATE annulus_engine annulus_warnings benchmark::benchmark
        nlohmann_json::nlohmann_json)
      if(TARGET annulus_server)
        target_link_libraries(${name} PRIVATE annulus_server)
      endif()
      # Benchmarks run under the `slow` label only (CI skips it).
      add_test(NAME bench.${name} COMMAND ${name} --benchmark_min_time=0.05)
      set_tests_properties(bench.${name} PROPERTIES LABELS "slow;bench" TIMEOUT 7200)
    endforeach()
  endif()
endif()
