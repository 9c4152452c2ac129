# SuiteSparse 5 on Debian ships no CMake config for CHOLMOD/KLU: find them by hand
# and expose imported targets SuiteSparse::cholmod and SuiteSparse::klu.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(part cholmod klu)
  find_library(SUITESPARSE_${part}_LIBRARY ${part} REQUIRED)
  add_library(SuiteSparse::${part} UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::${part} PROPERTIES
    IMPORTED_LOCATION "${SUITESPARSE_${part}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SUITESPARSE_INCLUDE_DIR}")
endforeach()
message(STATUS "SuiteSparse: ${SUITESPARSE_cholmod_LIBRARY} ${SUITESPARSE_klu_LIBRARY}")
