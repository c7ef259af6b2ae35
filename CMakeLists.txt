cmake_minimum_required(VERSION 3.25)
project(roeopt VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(Catch2 2 REQUIRED)

# The commit is recorded in every result file (HDF5 root attribute git_commit).
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE ROEOPT_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ROEOPT_GIT_COMMIT)
  set(ROEOPT_GIT_COMMIT "unknown")
endif()
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/roeopt_version.hpp @ONLY)

# -Warray-bounds and -Wmaybe-uninitialized give false positives inside Eigen with GCC 12.
set(ROEOPT_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion -Wno-array-bounds -Wno-maybe-uninitialized)

# One library: core <- dynamics <- ocp <- solve <- sweep <- io.  Only src/io
# sees yaml-cpp and HDF5; only src/sweep sees OpenMP.
file(GLOB ROEOPT_NUMERIC_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/dynamics/*.cpp src/ocp/*.cpp src/solve/*.cpp)
file(GLOB ROEOPT_SWEEP_SOURCES CONFIGURE_DEPENDS src/sweep/*.cpp)
file(GLOB ROEOPT_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)

add_library(roeopt_lib STATIC ${ROEOPT_NUMERIC_SOURCES} ${ROEOPT_SWEEP_SOURCES} ${ROEOPT_IO_SOURCES})
target_include_directories(roeopt_lib PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(roeopt_lib PUBLIC Eigen3::Eigen Boost::headers)
target_link_libraries(roeopt_lib PRIVATE yaml-cpp ${HDF5_C_LIBRARIES})
target_include_directories(roeopt_lib PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_options(roeopt_lib PRIVATE ${ROEOPT_WARNINGS})
if(ROEOPT_SWEEP_SOURCES)
  set_source_files_properties(${ROEOPT_SWEEP_SOURCES} PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
endif()
target_link_libraries(roeopt_lib PUBLIC OpenMP::OpenMP_CXX)

file(GLOB ROEOPT_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(roeopt ${ROEOPT_APP_SOURCES})
target_link_libraries(roeopt PRIVATE roeopt_lib)
target_compile_options(roeopt PRIVATE ${ROEOPT_WARNINGS})

enable_testing()
file(GLOB ROEOPT_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cpp)
add_executable(roeopt_tests tests/main.cpp ${ROEOPT_TEST_SOURCES})
target_link_libraries(roeopt_tests PRIVATE roeopt_lib Catch2::Catch2)
target_compile_definitions(roeopt_tests PRIVATE
  ROEOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ROEOPT_BINARY="$<TARGET_FILE:roeopt>")
add_dependencies(roeopt_tests roeopt)

include(${Catch2_DIR}/Catch.cmake OPTIONAL RESULT_VARIABLE ROEOPT_CATCH_CMAKE)
add_test(NAME unit COMMAND roeopt_tests "[unit]")
add_test(NAME numeric COMMAND roeopt_tests "[numeric]")
add_test(NAME regression COMMAND roeopt_tests "[regression]")
add_test(NAME cli COMMAND roeopt_tests "[cli]")

# Benchmarks (not tests: timings flake on shared machines). scripts/bench-solve.sh runs it.
add_executable(roeopt_bench_solve tests/bench/solve_bench.cpp)
target_link_libraries(roeopt_bench_solve PRIVATE roeopt_lib)
add_executable(roeopt_bench_random tests/bench/random_bench.cpp)
target_link_libraries(roeopt_bench_random PRIVATE roeopt_lib)
add_executable(roeopt_bench_truth tests/bench/truth_bench.cpp)
target_link_libraries(roeopt_bench_truth PRIVATE roeopt_lib)

# End-to-end script tests: a real single-node SLURM (skipped, exit 77, where it cannot
# start) and the plotting scripts on small result files.
add_test(NAME slurm COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm_test.sh $<TARGET_FILE:roeopt>)
set_tests_properties(slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME plots COMMAND ${CMAKE_SOURCE_DIR}/tests/plot_scripts_test.sh ${CMAKE_BINARY_DIR})
# Exit 77 where /usr/bin/python3 lacks numpy, h5py or matplotlib: reported as skipped.
set_tests_properties(plots PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
