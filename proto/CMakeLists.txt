# annulus_proto: C++ messages and gRPC stubs generated from proto/annulus/v1/*.proto.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
# google/rpc: the standard error-detail messages (BadRequest) carried in gRPC error trailers;
# grpc/health/v1: the standard health protocol (client stubs, reflection).
file(GLOB ANNULUS_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/annulus/v1/*.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/google/rpc/*.proto ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/*.proto)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
set(gen_srcs)
foreach(p ${ANNULUS_PROTOS})
  get_filename_component(stem ${p} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${p})
  get_filename_component(reldir ${rel} DIRECTORY)
  set(out ${gen_dir}/${reldir}/${stem}.pb.cc ${gen_dir}/${reldir}/${stem}.pb.h
          ${gen_dir}/${reldir}/${stem}.grpc.pb.cc ${gen_dir}/${reldir}/${stem}.grpc.pb.h)
  add_custom_command(OUTPUT ${out}
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${gen_dir} --grpc_out=${gen_dir}
      --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${p}
    DEPENDS ${p} VERBATIM)
  list(APPEND gen_srcs ${gen_dir}/${reldir}/${stem}.pb.cc ${gen_dir}/${reldir}/${stem}.grpc.pb.cc)
endforeach()
add_library(annulus_proto STATIC ${gen_srcs})
target_include_directories(annulus_proto PUBLIC ${gen_dir})
target_link_libraries(annulus_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
