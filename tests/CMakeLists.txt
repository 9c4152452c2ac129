find_package(GTest REQUIRED)
include(GoogleTest)

add_library(offdyn_test_util STATIC test_util.cpp)
target_link_libraries(offdyn_test_util PUBLIC offdyn_builtin GTest::gtest)
target_compile_definitions(offdyn_test_util PUBLIC
  OFFDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OFFDYN_BIN="$<TARGET_FILE:offdyn>"
  OFFDYN_PLUGIN_SO="$<TARGET_FILE:offdyn_example_plugin>")

# One executable per area keeps rebuilds small on a 2-core machine.
foreach(t loader elements motions solvers verification registry cli joints statics sea hydro lines beam staging jacobians ga_adaptive stable_statics andrews authoring locks contact_friction sheaves tutorial robustness crane gantry checkpoint plasticity planar roller slay reel events)
  add_executable(test_${t} test_${t}.cpp)
  target_link_libraries(test_${t} PRIVATE offdyn_test_util GTest::gtest_main)
  gtest_discover_tests(test_${t} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
endforeach()
add_dependencies(test_cli offdyn offdyn_example_plugin)
add_dependencies(test_authoring offdyn)
add_dependencies(test_tutorial offdyn)
add_dependencies(test_plasticity offdyn)
add_dependencies(test_planar offdyn)
add_executable(test_post test_post.cpp)
target_link_libraries(test_post PRIVATE offdyn_test_util GTest::gtest_main)
target_compile_definitions(test_post PRIVATE OFFDYN_PYTHON_EXE="${OFFDYN_PYTHON}")
gtest_discover_tests(test_post WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
add_dependencies(test_post offdyn)
add_dependencies(test_robustness offdyn)
add_dependencies(test_checkpoint offdyn)
add_dependencies(test_roller offdyn)
add_dependencies(test_events offdyn)
# The neural-network surrogate; its training test runs scripts/train_surrogate.py (python3-sklearn).
add_executable(test_surrogate test_surrogate.cpp)
target_link_libraries(test_surrogate PRIVATE offdyn_test_util GTest::gtest_main)
target_compile_definitions(test_surrogate PRIVATE OFFDYN_PYTHON_EXE="${OFFDYN_PYTHON}")
gtest_discover_tests(test_surrogate WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
add_dependencies(test_surrogate offdyn)
# The result formats read back with VTK's and HDF5's own readers, where the build has them.
add_executable(test_results test_results.cpp)
target_link_libraries(test_results PRIVATE offdyn_test_util GTest::gtest_main)
if(VTK_FOUND)
  target_compile_definitions(test_results PRIVATE OFFDYN_HAVE_VTK)
  target_link_libraries(test_results PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
endif()
if(HDF5_FOUND)
  target_compile_definitions(test_results PRIVATE OFFDYN_HAVE_HDF5)
  target_link_libraries(test_results PRIVATE HDF5::HDF5)
endif()
gtest_discover_tests(test_results WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
add_dependencies(test_results offdyn)

# The allocation test replaces global operator new, so it has its own main.
add_executable(test_no_alloc test_no_alloc.cpp)
target_link_libraries(test_no_alloc PRIVATE offdyn_test_util GTest::gtest_main)
gtest_discover_tests(test_no_alloc WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Studies (sweep, limits; issue 19); the MPI test runs where MPI was found.
add_executable(test_sweep test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE offdyn_test_util offdyn_study GTest::gtest_main)
if(OFFDYN_SANITIZE)
  # Under LeakSanitizer the MPI test's ranks report what Open MPI leaves
  # allocated at MPI_Finalize; scripts/lsan.supp names its libraries, and
  # the slow unwinder is needed for their frames to show in the stacks.
  gtest_discover_tests(test_sweep WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30
    PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/scripts/lsan.supp:fast_unwind_on_malloc=0")
else()
  gtest_discover_tests(test_sweep WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
endif()
add_dependencies(test_sweep offdyn)
target_compile_definitions(test_sweep PRIVATE OFFDYN_PYTHON_EXE="${OFFDYN_PYTHON}")
if(MPI_CXX_FOUND)
  target_compile_definitions(test_sweep PRIVATE OFFDYN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
