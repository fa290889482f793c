# A rig-software stand-in that embeds the installed annulus engine (no gRPC).
cmake_minimum_required(VERSION 3.25)
project(annulus_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(annulus 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE annulus::engine)
