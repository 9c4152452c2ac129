# study/: sweeps, limiting-weather search, the process pool and the MPI
# dispatcher. MPI (Debian's OpenMPI) is optional: without it the studies run
# on the local pool only.
add_library(offdyn_study STATIC grid.cpp run_case.cpp pool.cpp sweep.cpp limits.cpp mpi.cpp surrogate.cpp)
target_include_directories(offdyn_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(offdyn_study PUBLIC offdyn_solvers offdyn_engine PRIVATE offdyn_post)
if(MPI_CXX_FOUND)
  target_link_libraries(offdyn_study PRIVATE MPI::MPI_CXX)
  target_compile_definitions(offdyn_study PRIVATE OFFDYN_WITH_MPI)
  message(STATUS "offdyn: MPI found (${MPIEXEC_EXECUTABLE}): `mpirun -n K offdyn sweep` distributes cases")
else()
  message(STATUS "offdyn: MPI not found: sweeps run on the local pool only")
endif()
