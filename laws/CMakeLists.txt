# Builds the powderpack LAMMPS plugin (powderpack.so) and a C-ABI library of the
# engine-free law (libpowderlaw.so, used by the tests to check powder_law.h itself).
# The lammps wheel's CMake package points at the wrong prefix, so the include
# directories and liblammps.so.0 are named directly (LAMMPS_SITE = the wheel's
# site-packages/lammps folder, MPI_INCLUDE = the folder with mpi.h).
cmake_minimum_required(VERSION 3.16)
project(powderpack_laws CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# the engine itself is built -O2/-O3 without asserts; so is the plugin
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

set(LAMMPS_SITE "" CACHE PATH "site-packages/lammps of the lammps wheel")
set(MPI_INCLUDE "" CACHE PATH "folder holding mpi.h (the mpich wheel's <venv>/include)")
if(NOT EXISTS "${LAMMPS_SITE}/include/lammps/pair.h")
  message(FATAL_ERROR "LAMMPS_SITE=${LAMMPS_SITE} has no include/lammps/pair.h")
endif()
if(NOT EXISTS "${MPI_INCLUDE}/mpi.h")
  message(FATAL_ERROR "MPI_INCLUDE=${MPI_INCLUDE} has no mpi.h")
endif()

add_library(powderpack MODULE
  lammps/powder_plugin.cpp
  lammps/pair_powder.cpp
  lammps/fix_powder_history.cpp
  lammps/fix_powder_floor.cpp
  lammps/fix_powder_drag.cpp)
target_include_directories(powderpack PRIVATE
  "${LAMMPS_SITE}/include/lammps" "${MPI_INCLUDE}" "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(powderpack PRIVATE LAMMPS_SMALLBIG)
target_link_libraries(powderpack PRIVATE "${LAMMPS_SITE}/liblammps.so.0")
set_target_properties(powderpack PROPERTIES PREFIX "" SUFFIX ".so"
  INSTALL_RPATH "${LAMMPS_SITE}" BUILD_WITH_INSTALL_RPATH ON)

add_library(powderlaw SHARED capi/powder_law_capi.cpp)
target_include_directories(powderlaw PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
