# Debian 12's SuiteSparse 5.12 ships no CMake config: find the pieces we use.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod umfpack klu amd colamd camd ccolamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
endforeach()
if(NOT TARGET SuiteSparse::cholmod)
  add_library(SuiteSparse::cholmod INTERFACE IMPORTED)
  target_include_directories(SuiteSparse::cholmod INTERFACE ${SUITESPARSE_INCLUDE_DIR})
  target_link_libraries(SuiteSparse::cholmod INTERFACE
    ${SUITESPARSE_cholmod_LIBRARY} ${SUITESPARSE_umfpack_LIBRARY} ${SUITESPARSE_klu_LIBRARY}
    ${SUITESPARSE_amd_LIBRARY} ${SUITESPARSE_colamd_LIBRARY} ${SUITESPARSE_camd_LIBRARY}
    ${SUITESPARSE_ccolamd_LIBRARY} ${SUITESPARSE_btf_LIBRARY} ${SUITESPARSE_suitesparseconfig_LIBRARY})
endif()
