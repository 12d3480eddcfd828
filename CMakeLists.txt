cmake_minimum_required(VERSION 3.25)
project(drumseg VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# -O2 -g is the tested configuration; the engine's hot loops are written for it.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g")

option(DRUMSEG_WERROR "Treat warnings as errors" OFF)
option(DRUMSEG_NATIVE "Tune for the build machine (-march=native)" ON)
option(DRUMSEG_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DRUMSEG_BENCH "Build the benchmark programs of bench/" ON)
# The slab backend (dem/slab_backend.hpp) runs a drum on several MPI ranks. AUTO builds it where
# find_package finds MPI (Debian: openmpi-bin, libopenmpi-dev); OFF builds the program without MPI.
set(DRUMSEG_MPI AUTO CACHE STRING "Build the MPI slab backend: AUTO, ON or OFF")
set_property(CACHE DRUMSEG_MPI PROPERTY STRINGS AUTO ON OFF)

add_compile_options(-Wall -Wextra -Wpedantic -fno-math-errno)
if(DRUMSEG_WERROR)
  add_compile_options(-Werror)
  # GCC 12 flags the deliberately undefined vectors (_mm256_undefined_pd) inside its own AVX-512
  # headers, reached through Eigen's products, as uninitialised (GCC PR 105593, fixed in GCC 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-error=uninitialized -Wno-error=maybe-uninitialized)
  endif()
endif()
if(DRUMSEG_NATIVE)
  add_compile_options(-march=native)
  # GCC 12 tunes AMD Zen 4 and Zen 5 as Zen 3 and vectorises the pair loop's indexed loads with
  # AVX-512 gathers, which those cores run slower than scalar loads: the force phase takes ~25 %
  # fewer cycles without them (bench/results/README.md, floor_ab). Other CPUs keep them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native -Q --help=target
                    OUTPUT_VARIABLE drumseg_native_target ERROR_QUIET)
    include(CheckCXXCompilerFlag)
    check_cxx_compiler_flag("-mtune-ctrl=^use_gather" DRUMSEG_HAS_NO_GATHER)
    if(drumseg_native_target MATCHES "-mtune=[ \t]+znver" AND DRUMSEG_HAS_NO_GATHER)
      add_compile_options(-mtune-ctrl=^use_gather)
    endif()
  endif()
endif()
if(DRUMSEG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(GTest REQUIRED)
set(DRUMSEG_HAVE_MPI OFF)
if(DRUMSEG_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(DRUMSEG_HAVE_MPI ON)
elseif(DRUMSEG_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX)
  set(DRUMSEG_HAVE_MPI ${MPI_CXX_FOUND})
elseif(NOT DRUMSEG_MPI STREQUAL "OFF")
  message(FATAL_ERROR "DRUMSEG_MPI: ${DRUMSEG_MPI} is none of AUTO, ON, OFF")
endif()
message(STATUS "drumseg: MPI slab backend ${DRUMSEG_HAVE_MPI}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++)

# Provenance written into every run file.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE DRUMSEG_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DRUMSEG_GIT_COMMIT)
  set(DRUMSEG_GIT_COMMIT "unknown")
endif()

add_subdirectory(fields)
add_subdirectory(dem)
add_subdirectory(continuum)
add_subdirectory(coupling)
add_subdirectory(apps)
if(DRUMSEG_BENCH)
  add_subdirectory(bench)
endif()

enable_testing()
add_subdirectory(tests)
