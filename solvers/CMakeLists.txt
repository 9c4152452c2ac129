# Time integrators. SUNDIALS (IDAS, KINSOL) and SuiteSparse are linked here
# for the implicit and static solvers.
add_library(offdyn_solvers STATIC rk4.cpp dopri5.cpp newton_pattern.cpp static_solver.cpp static_restarts.cpp static_stability.cpp generalized_alpha.cpp generalized_alpha_newton.cpp idas.cpp idas_residual.cpp)
target_link_libraries(offdyn_solvers PUBLIC offdyn_engine PRIVATE SUNDIALS::parts SuiteSparse::klu SuiteSparse::cholmod)
