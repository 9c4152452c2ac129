# The engine: loader, registry, model, system assembly, time functions, output.
# Built as a shared library so plugins link against the same registry API.
add_library(offdyn_engine SHARED
  math.cpp diagnostics.cpp source_map.cpp expression.cpp params.cpp registry.cpp
  model.cpp model_builder.cpp constraint.cpp constraint_solver.cpp scene.cpp case_patch.cpp pattern.cpp stages.cpp compare.cpp jacobian.cpp local_jacobian.cpp stability.cpp system.cpp system_stage.cpp runner.cpp ranges.cpp events.cpp plugin.cpp sum_channels.cpp redundant_rows.cpp planar.cpp checkpoint.cpp
  motions/harmonic_motion.cpp motions/expr_motion.cpp motions/table_motion.cpp)
target_include_directories(offdyn_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(offdyn_engine PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json SuiteSparse::cholmod
                      PRIVATE muparser::muparser ${CMAKE_DL_LIBS})
# The optional result formats (engine/vtk_series.hpp, engine/hdf5_results.hpp)
# on their own, so that only they see VTK's and HDF5's flags; without the
# library each compiles to a stub that says so.
add_library(offdyn_result_formats STATIC vtk_series.cpp hdf5_results.cpp)
target_include_directories(offdyn_result_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(offdyn_result_formats PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json SuiteSparse::cholmod)
if(VTK_FOUND)
  target_compile_definitions(offdyn_result_formats PRIVATE OFFDYN_HAVE_VTK)
  target_link_libraries(offdyn_result_formats PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::FiltersSources)
endif()
if(HDF5_FOUND)
  target_compile_definitions(offdyn_result_formats PRIVATE OFFDYN_HAVE_HDF5)
  target_link_libraries(offdyn_result_formats PRIVATE HDF5::HDF5)
endif()
target_link_libraries(offdyn_engine PRIVATE offdyn_result_formats)
