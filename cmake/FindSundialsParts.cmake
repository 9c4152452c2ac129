# SUNDIALS 6: the Debian CMake config drags in MPI and Fortran targets, so the
# few libraries the solvers use are found directly (IDAS, KINSOL, KLU linear solver).
find_path(SUNDIALS_INCLUDE_DIR idas/idas.h REQUIRED)
set(SUNDIALS_LIBRARIES "")
foreach(part idas kinsol sunlinsolklu sunmatrixsparse nvecserial)
  find_library(SUNDIALS_${part}_LIBRARY sundials_${part} REQUIRED)
  list(APPEND SUNDIALS_LIBRARIES ${SUNDIALS_${part}_LIBRARY})
endforeach()
add_library(SUNDIALS::parts INTERFACE IMPORTED)
set_target_properties(SUNDIALS::parts PROPERTIES
  INTERFACE_LINK_LIBRARIES "${SUNDIALS_LIBRARIES};SuiteSparse::klu"
  INTERFACE_INCLUDE_DIRECTORIES "${SUNDIALS_INCLUDE_DIR}")
file(STRINGS "${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _sv REGEX "define SUNDIALS_VERSION ")
message(STATUS "SUNDIALS: ${_sv}")
