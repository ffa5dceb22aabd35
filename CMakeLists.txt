# fabricdrape: orthotropic cloth draping on measured fabric.
#
# Targets
#   fabricdrape_common shared library: error types and formatting, used by all others.
#   fabricdrape_core   shared library: fabric model, mesh I/O (assimp), collision (CGAL),
#                      Simbody glue. Speaks Eigen at its interface.
#   fabricdrape_cvode  shared library: everything that touches SUNDIALS CVODE. It links the
#                      SUNDIALS static archives with hidden symbols, because Debian's
#                      libSimTKmath exports ~100 SUNDIALS symbols of an older CPodes
#                      (see docs/stack.md, "symbol clash").
#   _core              the pybind11 extension of the Python package (only when
#                      FABRICDRAPE_PYTHON=ON, which scikit-build-core sets).
#   fabricdrape_tests  GoogleTest executable for ctest (FABRICDRAPE_TESTS=ON).
cmake_minimum_required(VERSION 3.22)
project(fabricdrape VERSION 0.1.0 LANGUAGES CXX)

option(FABRICDRAPE_PYTHON "Build the pybind11 extension" OFF)
option(FABRICDRAPE_TESTS "Build the C++ tests (ctest)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunmatrixsparse)
find_package(CGAL 5.5 REQUIRED CONFIG)
find_package(assimp 5.2 REQUIRED CONFIG)
find_package(Threads REQUIRED)

# --- fabricdrape_common: errors and formatting shared by every library ----------------------
file(GLOB_RECURSE FD_COMMON_SOURCES CONFIGURE_DEPENDS cpp/fabricdrape/common/*.cpp)
add_library(fabricdrape_common SHARED ${FD_COMMON_SOURCES})
target_include_directories(fabricdrape_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp> $<INSTALL_INTERFACE:include>)
target_link_libraries(fabricdrape_common PUBLIC Threads::Threads)

# --- fabricdrape_cvode: the only place SUNDIALS is compiled or linked -----------------------
file(GLOB_RECURSE FD_CVODE_SOURCES CONFIGURE_DEPENDS cpp/fabricdrape/integrate/*.cpp)
add_library(fabricdrape_cvode SHARED ${FD_CVODE_SOURCES})
target_include_directories(fabricdrape_cvode PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp> $<INSTALL_INTERFACE:include>)
target_link_libraries(fabricdrape_cvode
  PUBLIC Eigen3::Eigen fabricdrape_common
  PRIVATE SUNDIALS::cvode_static SUNDIALS::nvecserial_static SUNDIALS::sunmatrixsparse_static)
set_target_properties(fabricdrape_cvode PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(fabricdrape_cvode PRIVATE FABRICDRAPE_BUILDING_CVODE)
target_link_options(fabricdrape_cvode PRIVATE "LINKER:--exclude-libs,ALL")
# The same roundings as SUNDIALS's serial vector operations (serial_vector_ops.hpp).
set_source_files_properties(cpp/fabricdrape/integrate/serial_vector_ops.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# --- fabricdrape_core ------------------------------------------------------------------------
file(GLOB_RECURSE FD_CORE_SOURCES CONFIGURE_DEPENDS cpp/fabricdrape/*.cpp)
list(FILTER FD_CORE_SOURCES EXCLUDE REGEX ".*/(integrate|common)/.*")
add_library(fabricdrape_core SHARED ${FD_CORE_SOURCES})
target_include_directories(fabricdrape_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp> $<INSTALL_INTERFACE:include>)
target_link_libraries(fabricdrape_core
  PUBLIC Eigen3::Eigen fabricdrape_common fabricdrape_cvode SimTKsimbody SimTKmath SimTKcommon
  PRIVATE CGAL::CGAL assimp::assimp)
# Debian's Simbody is built without NDEBUG and its State layout depends on it: every file
# that includes Simbody headers must be compiled with NDEBUG undefined (docs/stack.md).
target_compile_options(fabricdrape_core PUBLIC -UNDEBUG)
# -UNDEBUG would also switch on Eigen's internal assertions in every hot loop; Eigen has its
# own switch, which changes no layout.
target_compile_definitions(fabricdrape_core PUBLIC $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(fabricdrape_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_compile_options(fabricdrape_cvode PRIVATE -Wall -Wextra -Wno-unused-parameter)
endif()

# --- Python extension ------------------------------------------------------------------------
if(FABRICDRAPE_PYTHON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 3 CONFIG REQUIRED)
  file(GLOB_RECURSE FD_BINDING_SOURCES CONFIGURE_DEPENDS bindings/*.cpp)
  pybind11_add_module(_core ${FD_BINDING_SOURCES})
  target_include_directories(_core PRIVATE bindings)
  target_link_libraries(_core PRIVATE fabricdrape_core)
  set_target_properties(_core fabricdrape_core fabricdrape_cvode fabricdrape_common PROPERTIES
    INSTALL_RPATH "$ORIGIN")
  install(TARGETS _core fabricdrape_core fabricdrape_cvode fabricdrape_common
    LIBRARY DESTINATION fabricdrape)
endif()

# --- C++ tests -------------------------------------------------------------------------------
if(FABRICDRAPE_TESTS)
  find_package(GTest REQUIRED CONFIG)
  enable_testing()
  file(GLOB_RECURSE FD_TEST_SOURCES CONFIGURE_DEPENDS tests/cpp/*.cpp)
  add_executable(fabricdrape_tests ${FD_TEST_SOURCES})
  target_include_directories(fabricdrape_tests PRIVATE tests/cpp)
  target_link_libraries(fabricdrape_tests PRIVATE fabricdrape_core GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  # Single-threaded OpenBLAS, as the Python package sets it (see py/fabricdrape/__init__.py):
  # its thread pool is much slower on a busy 2-core machine.
  gtest_discover_tests(fabricdrape_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endif()
