cmake_minimum_required(VERSION 3.22)
project(winnow VERSION 0.1.0 LANGUAGES C CXX)

option(WINNOW_CUDA "Compile the shared kernels with nvcc for NVIDIA GPUs" OFF)
option(WINNOW_BUILD_TESTS "Build the test suite" ON)
option(WINNOW_CUDA_FMAD "Let nvcc fuse multiply-adds (OFF: -fmad=false, for bitwise GPU-CPU comparisons)" ON)
option(WINNOW_DEVICE_CHECK "CPU build whose device memory traps host access outside kernels (docs/architecture.md)" OFF)
if(WINNOW_DEVICE_CHECK AND WINNOW_CUDA)
  message(FATAL_ERROR "WINNOW_DEVICE_CHECK checks the CPU back end; it cannot be combined with WINNOW_CUDA")
endif()
option(WINNOW_SANITIZE "CPU build with AddressSanitizer and UndefinedBehaviorSanitizer (.ci/run's sanitizer stage)" OFF)
if(WINNOW_SANITIZE AND (WINNOW_CUDA OR WINNOW_DEVICE_CHECK))
  message(FATAL_ERROR "WINNOW_SANITIZE is a plain CPU build: it cannot be combined with WINNOW_CUDA or WINNOW_DEVICE_CHECK "
                      "(the device-check arena's own fault handler and ASan's would fight)")
endif()
if(WINNOW_SANITIZE)
  # Recoverable, so that .ci/ubsan.supp can silence findings in third-party
  # headers; UBSAN_OPTIONS=halt_on_error=1 (.ci/run) makes every other one
  # stop the process, so a test that triggers one fails.
  set(winnow_sanitize -fsanitize=address,undefined -fno-omit-frame-pointer)
  add_compile_options(${winnow_sanitize})
  add_link_options(${winnow_sanitize})
endif()
option(WINNOW_FUZZ "Clang build of the reader fuzzers (fuzz/readers, fuzz/run_reader_fuzz.sh)" OFF)
if(WINNOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR WINNOW_CUDA OR WINNOW_DEVICE_CHECK OR WINNOW_SANITIZE)
    message(FATAL_ERROR "WINNOW_FUZZ needs clang++ (CXX=clang++) and a plain CPU build (libFuzzer is clang's); "
                        "fuzz/run_reader_fuzz.sh configures it")
  endif()
  # Every library is instrumented for coverage and checked by ASan + UBSan;
  # only the fuzz targets link libFuzzer's main (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # The readers believe the machine has 1 GiB (core/machine_memory.cpp).
  add_compile_definitions(WINNOW_FUZZ_MEMORY_BYTES=1073741824)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)

if(WINNOW_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 80 90)
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  find_package(CUDAToolkit REQUIRED)
endif()

include(cmake/WinnowKernels.cmake)

# The Fortran 2003 module of the client library (include/winnow/winnow.f90)
# and its example: built and run by the suite, since Fortran codes are among
# the CFD codes the link is for. scripts/setup installs gfortran. Off in the
# fuzzing build (clang's fuzzer flags are not gfortran's).
option(WINNOW_FORTRAN "Build the Fortran module and example of the client library (needs gfortran)" ON)
if(WINNOW_FUZZ)
  set(WINNOW_FORTRAN OFF)
endif()
if(WINNOW_FORTRAN)
  include(CheckLanguage)
  check_language(Fortran)
  if(NOT CMAKE_Fortran_COMPILER)
    message(FATAL_ERROR "No Fortran compiler for the client library's Fortran example: install gfortran "
                        "(scripts/setup does) or configure with -DWINNOW_FORTRAN=OFF")
  endif()
  enable_language(Fortran)
endif()

add_subdirectory(src)
add_subdirectory(apps)
add_subdirectory(bench)
add_subdirectory(examples)
if(WINNOW_FUZZ)
  add_subdirectory(fuzz)
endif()
if(WINNOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
