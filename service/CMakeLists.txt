# service/: thin adapters over engine/: the `annulus` CLI and (with gRPC) the server.
file(GLOB ANNULUS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
file(GLOB ANNULUS_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*.cpp)

if(ANNULUS_BUILD_SERVICE AND ANNULUS_SERVER_SOURCES)
  find_package(prometheus-cpp CONFIG REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(civetweb CONFIG REQUIRED)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  add_library(annulus_server STATIC ${ANNULUS_SERVER_SOURCES})
  target_include_directories(annulus_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(annulus_server
    PUBLIC annulus_engine annulus_jobs annulus_proto gRPC::grpc++ gRPC::grpc++_reflection
           prometheus-cpp::core prometheus-cpp::pull SQLite::SQLite3 nlohmann_json::nlohmann_json
    PRIVATE annulus_warnings civetweb::civetweb-cpp yaml-cpp)
  target_compile_definitions(annulus_server PUBLIC ANNULUS_HAVE_SERVER=1)
endif()

add_executable(annulus ${ANNULUS_CLI_SOURCES})
target_include_directories(annulus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(annulus PRIVATE annulus_engine annulus_warnings nlohmann_json::nlohmann_json yaml-cpp)
if(TARGET annulus_server)
  target_link_libraries(annulus PRIVATE annulus_server)
endif()
install(TARGETS annulus RUNTIME DESTINATION bin)

# service/jobs: the durable recomputation job store and worker pool (SQLite; no gRPC).
find_package(SQLite3 REQUIRED)
file(GLOB ANNULUS_JOBS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cpp)
add_library(annulus_jobs STATIC ${ANNULUS_JOBS_SOURCES})
target_include_directories(annulus_jobs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(annulus_jobs PUBLIC annulus_engine SQLite::SQLite3 Threads::Threads
  PRIVATE annulus_warnings)
target_link_libraries(annulus PRIVATE annulus_jobs)
