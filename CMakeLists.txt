cmake_minimum_required(VERSION 3.18)
project(lianpu LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LIANPU_BUILD_PYTHON "Build the Python module lianpu._core" ON)
option(LIANPU_BUILD_TESTS "Build the C++ unit tests (GoogleTest)" OFF)
option(LIANPU_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(glm CONFIG QUIET)
if(NOT glm_FOUND)
  message(FATAL_ERROR
    "lianpu needs the GLM headers, and CMake could not find glmConfig.cmake.\n"
    "On Debian or Ubuntu: sudo apt-get install libglm-dev\n"
    "Elsewhere: install GLM (>= 0.9.9) and pass -Dglm_DIR=<dir with glmConfig.cmake>.")
endif()

# Portable baseline: no -march=native. The hot loops carry their own x86-64-v3 clones
# (see cpp/include/lianpu/simd.hpp), chosen at load time.
# -fno-math-errno: nothing reads errno, and it lets sqrt vectorise.
# -Wno-psabi: the vector types never cross a public interface (see cpp/src/vec4.hpp).
set(LIANPU_FLAGS -O3 -fno-math-errno -Wall -Wextra -Wno-psabi)
if(LIANPU_SANITIZE)
  list(APPEND LIANPU_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
       -fno-sanitize-recover=undefined -DLIANPU_NO_DISPATCH)
endif()

add_library(lianpu_core STATIC
  cpp/src/accumulate.cpp
  cpp/src/bound.cpp
  cpp/src/cubic_fit.cpp
  cpp/src/ffd_block.cpp
  cpp/src/flatten.cpp
  cpp/src/inverse_map.cpp
  cpp/src/lattice.cpp
  cpp/src/nearest.cpp
  cpp/src/rasterize.cpp
)
target_include_directories(lianpu_core PUBLIC cpp/include)
target_link_libraries(lianpu_core PUBLIC glm::glm)
target_compile_options(lianpu_core PRIVATE ${LIANPU_FLAGS})
if(LIANPU_SANITIZE)
  target_link_options(lianpu_core PUBLIC -fsanitize=address,undefined)
endif()

if(LIANPU_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp
    cpp/bindings/bind_accumulate.cpp
    cpp/bindings/bind_cubic_fit.cpp
    cpp/bindings/bind_flatten.cpp
    cpp/bindings/bind_lattice.cpp
    cpp/bindings/bind_nearest.cpp
    cpp/bindings/bind_rasterize.cpp
  )
  target_link_libraries(_core PRIVATE lianpu_core)
  target_compile_options(_core PRIVATE -O3)
  install(TARGETS _core LIBRARY DESTINATION lianpu)
  # The pattern bank and the AU bank ship inside the package (lianpu/patterns, lianpu/au_bank)
  # so that a pip-installed lianpu finds them; the authoring tools stay in the repository.
  install(DIRECTORY patterns/ DESTINATION lianpu/patterns PATTERN "authoring" EXCLUDE)
  install(DIRECTORY au_bank/ DESTINATION lianpu/au_bank PATTERN "authoring" EXCLUDE)
endif()

if(LIANPU_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG QUIET)
  if(NOT GTest_FOUND)
    find_package(GTest QUIET)
  endif()
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "The C++ tests need GoogleTest. On Debian or Ubuntu: "
                        "sudo apt-get install libgtest-dev")
  endif()
  add_executable(lianpu_tests
    cpp/tests/test_accumulate.cpp
    cpp/tests/test_bernstein.cpp
    cpp/tests/test_cubic_fit.cpp
    cpp/tests/test_errors.cpp
    cpp/tests/test_flatten.cpp
    cpp/tests/test_lattice.cpp
    cpp/tests/test_nearest.cpp
    cpp/tests/test_rasterize.cpp
  )
  find_package(Threads REQUIRED)
  target_link_libraries(lianpu_tests PRIVATE lianpu_core GTest::gtest GTest::gtest_main
                        Threads::Threads)
  target_compile_options(lianpu_tests PRIVATE ${LIANPU_FLAGS})
  include(GoogleTest)
  gtest_discover_tests(lianpu_tests)
endif()
