cmake_minimum_required(VERSION 3.22)
project(offdyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(OFFDYN_BUILD_TESTS "Build the test suite" ON)
option(OFFDYN_BUILD_BENCH "Build the benchmarks" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer over everything (engine,
# elements, plugins, the CLI and the tests); scripts/sanitize.sh runs it.
option(OFFDYN_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh configures build-fuzz with it).
option(OFFDYN_FUZZ "Build the libFuzzer targets (clang), everything with ASan and UBSan" OFF)
# The Python package (python/, docs/python.md), built when pybind11 is found.
option(OFFDYN_BUILD_PYTHON "Build the Python module offdyn if pybind11 is found" ON)

# Every dependency is a Debian package (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(muparser REQUIRED)
find_package(CLI11 REQUIRED)
# Optional: `mpirun -n K offdyn sweep` (study/); without it studies run on the local pool.
find_package(MPI COMPONENTS CXX QUIET)
include(cmake/FindSuiteSparseParts.cmake)
include(cmake/FindSundialsParts.cmake)
# Optional result formats (docs/results.md): the ParaView series with VTK
# (libvtk9-dev), results.h5 with HDF5 (libhdf5-dev). Without them offdyn
# builds and runs; `--vtk` and `--format hdf5` then say they are missing.
option(OFFDYN_WITH_VTK "Write ParaView series with VTK, if found" ON)
option(OFFDYN_WITH_HDF5 "Write results.h5 with HDF5, if found" ON)
if(OFFDYN_WITH_VTK)
  find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel IOXML FiltersSources)
endif()
if(OFFDYN_WITH_HDF5)
  enable_language(C)  # FindHDF5 compiles a C test program
  find_package(HDF5 QUIET COMPONENTS C)
endif()
message(STATUS "offdyn: VTK series ${VTK_FOUND} ${VTK_VERSION}, HDF5 results ${HDF5_FOUND} ${HDF5_VERSION}")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(OFFDYN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OFFDYN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OFFDYN_SANITIZE)
  # No recovery: an undefined behaviour ends the program, so a test fails on it.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(engine)
add_subdirectory(elements)
add_subdirectory(modules)
add_subdirectory(solvers)
add_subdirectory(post)
add_subdirectory(study)
add_subdirectory(cli)
if(OFFDYN_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(examples/plugin)
if(OFFDYN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(OFFDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OFFDYN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
