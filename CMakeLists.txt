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
# HL: the dimension scales (H5DS) of the tables' netCDF-4 /grid view.
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(OpenMP REQUIRED)
find_package(CLI11 CONFIG)
if(NOT CLI11_FOUND)
  message(FATAL_ERROR "CLI11 (the command-line parser of src/app) was not found: install Debian's libcli11-dev, e.g. with scripts/install-deps.sh")
endif()
find_package(Catch2 2 REQUIRED)

# The commit is recorded in every result file (HDF5 root attribute git_commit). The
# header is written at configure time and again at every build (scripts/version-header.cmake,
# which rewrites it only when the commit changed): a configure-time value alone went
# stale after `git pull` and a rebuild.
set(ROEOPT_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DINPUT=${CMAKE_SOURCE_DIR}/src/core/version.hpp.in
  -DOUTPUT=${CMAKE_BINARY_DIR}/generated/roeopt_version.hpp -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${ROEOPT_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/scripts/version-header.cmake)
add_custom_target(roeopt_version_header
  COMMAND ${CMAKE_COMMAND} ${ROEOPT_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/scripts/version-header.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/roeopt_version.hpp
  COMMENT "roeopt_version.hpp: the current git commit")

# -Warray-bounds and -Wmaybe-uninitialized give false positives inside Eigen with GCC 12.
set(ROEOPT_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion -Wno-array-bounds -Wno-maybe-uninitialized)

# Sanitizers, fuzzing and warnings as errors (CMakePresets.json: asan, tsan, ci;
# tests/README.md, "Sanitizers and presets"). ROEOPT_SANITIZE instruments every target; ROEOPT_FUZZ adds libFuzzer's coverage
# instrumentation and the harnesses of tests/fuzz (clang only).
set(ROEOPT_SANITIZE "" CACHE STRING "Sanitizers for every target: empty, address,undefined or thread")
option(ROEOPT_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
# Warnings are errors by default: Debian 12's GCC 12 is the supported toolchain, and CI
# builds the README's commands as they are, so a warning fails CI. Another compiler may
# warn where GCC 12 does not: -DROEOPT_WERROR=OFF.
option(ROEOPT_WERROR "Treat compiler warnings as errors" ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  list(REMOVE_ITEM ROEOPT_WARNINGS -Wno-maybe-uninitialized)  # GCC's; clang has no such warning
endif()
if(ROEOPT_WERROR)
  list(APPEND ROEOPT_WARNINGS -Werror)
endif()
if(ROEOPT_SANITIZE)
  # No recovery: a UBSan report fails the test that triggers it.
  add_compile_options(-fsanitize=${ROEOPT_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ROEOPT_SANITIZE})
endif()
if(ROEOPT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROEOPT_FUZZ needs clang++ (libFuzzer): use the asan preset, or -DCMAKE_CXX_COMPILER=clang++")
  endif()
endif()

# One library: core <- dynamics <- ocp <- solve <- sweep <- io.  Only src/io
# sees yaml-cpp and HDF5; only the sweep runner (src/sweep/sweep_runner.cpp) sees OpenMP.
file(GLOB ROEOPT_NUMERIC_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/dynamics/*.cpp src/ocp/*.cpp src/solve/*.cpp)
file(GLOB ROEOPT_SWEEP_SOURCES CONFIGURE_DEPENDS src/sweep/*.cpp)
file(GLOB ROEOPT_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)

add_library(roeopt_lib STATIC ${ROEOPT_NUMERIC_SOURCES} ${ROEOPT_SWEEP_SOURCES} ${ROEOPT_IO_SOURCES})
add_dependencies(roeopt_lib roeopt_version_header)
target_include_directories(roeopt_lib PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(roeopt_lib PUBLIC Eigen3::Eigen Boost::headers)
target_link_libraries(roeopt_lib PRIVATE yaml-cpp ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
target_include_directories(roeopt_lib PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_options(roeopt_lib PRIVATE ${ROEOPT_WARNINGS})
# Position-independent: the Python module (src/python) links this static library into a shared object.
set_target_properties(roeopt_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(ROEOPT_OPENMP_SOURCE ${CMAKE_SOURCE_DIR}/src/sweep/sweep_runner.cpp)
set_source_files_properties(${ROEOPT_OPENMP_SOURCE} PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
# OpenMP's compile flag only on the sweep runner (above), and its runtime linked
# privately: nothing that includes roeopt's headers is compiled with -fopenmp.
target_link_libraries(roeopt_lib PRIVATE $<LINK_ONLY:OpenMP::OpenMP_CXX>)

file(GLOB ROEOPT_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(roeopt ${ROEOPT_APP_SOURCES})
add_dependencies(roeopt roeopt_version_header)
target_link_libraries(roeopt PRIVATE roeopt_lib CLI11::CLI11)
target_compile_options(roeopt PRIVATE ${ROEOPT_WARNINGS})
# The executable takes HDF5 from Debian's static archives (libhdf5-dev ships them): the
# shared libhdf5_serial brings 32 more shared libraries (libcurl, libcrypto, GnuTLS,
# Kerberos, LDAP, for its S3 driver, which roeopt never opens), and loading them cost
# 7.6 of the 9.1 ms of CPU every run of roeopt paid before main (perf stat, `roeopt
# --version`: 9.1 ms shared, 1.5 ms static). The archives come first on the link line, so
# the shared copies roeopt_lib names are left unreferenced and --as-needed drops them.
# The tests, benchmarks, fuzzers and the Python module keep the shared libraries.
option(ROEOPT_STATIC_HDF5 "link the roeopt executable with HDF5's static archives where they exist" ON)
if(ROEOPT_STATIC_HDF5)
  set(ROEOPT_HDF5_ARCHIVES "")
  foreach(shared IN LISTS HDF5_HL_LIBRARIES HDF5_C_LIBRARIES)
    if(shared MATCHES "/libhdf5(_hl)?\\.so$")
      string(REGEX REPLACE "\\.so$" ".a" archive "${shared}")
      if(EXISTS "${archive}")
        list(APPEND ROEOPT_HDF5_ARCHIVES "${archive}")
      endif()
    endif()
  endforeach()
  list(LENGTH ROEOPT_HDF5_ARCHIVES ROEOPT_HDF5_ARCHIVE_COUNT)
  if(ROEOPT_HDF5_ARCHIVE_COUNT EQUAL 2)
    target_link_libraries(roeopt PRIVATE ${ROEOPT_HDF5_ARCHIVES})
    target_link_options(roeopt PRIVATE -Wl,--as-needed)
    set(ROEOPT_HDF5_LINKED_STATIC ON)
  else()
    message(STATUS "roeopt: HDF5's static archives were not found beside ${HDF5_C_LIBRARIES}: linking the shared ones")
  endif()
endif()

enable_testing()
if(ROEOPT_HDF5_LINKED_STATIC)
  # Fails if a change brings the shared HDF5 (and with it libcurl) back into roeopt.
  add_test(NAME static_hdf5_startup COMMAND sh -c "! ldd '$<TARGET_FILE:roeopt>' | grep -E 'libhdf5|libcurl'")
endif()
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
# The semi-analytic answers of the thesis cases, the smoke sweep and 200 random problems
# flown through the Odeint propagation (8 s of the Release ctest at d57c2bc; the
# ASan run leaves it out).
add_test(NAME crosscheck COMMAND roeopt_tests "[crosscheck]")

# Benchmarks (not tests: timings flake on shared machines). scripts/bench-solve.sh runs it.
add_executable(roeopt_bench_solve tests/bench/solve_bench.cpp)
target_link_libraries(roeopt_bench_solve PRIVATE roeopt_lib)
add_executable(roeopt_bench_eclipse tests/bench/eclipse_bench.cpp)
target_link_libraries(roeopt_bench_eclipse PRIVATE roeopt_lib)
add_executable(roeopt_bench_residual tests/bench/residual_bench.cpp)
target_link_libraries(roeopt_bench_residual PRIVATE roeopt_lib)
add_executable(roeopt_bench_random tests/bench/random_bench.cpp)
target_link_libraries(roeopt_bench_random PRIVATE roeopt_lib)
add_executable(roeopt_bench_truth tests/bench/truth_bench.cpp)
target_link_libraries(roeopt_bench_truth PRIVATE roeopt_lib)
add_executable(roeopt_bench_operations tests/bench/operations_bench.cpp)
target_link_libraries(roeopt_bench_operations PRIVATE roeopt_lib)
target_compile_definitions(roeopt_bench_operations PRIVATE ROEOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(roeopt_bench_isp_trade tests/bench/isp_trade_bench.cpp)
target_link_libraries(roeopt_bench_isp_trade PRIVATE roeopt_lib)
target_compile_definitions(roeopt_bench_isp_trade PRIVATE ROEOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# End-to-end script tests: a real single-node SLURM (skipped, exit 77, where it cannot
# start) and the plotting scripts on small result files.
add_test(NAME slurm COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm_test.sh $<TARGET_FILE:roeopt>)
set_tests_properties(slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME plots COMMAND ${CMAKE_SOURCE_DIR}/tests/plot_scripts_test.sh ${CMAKE_BINARY_DIR})
# Exit 77 where /usr/bin/python3 lacks numpy, h5py or matplotlib: reported as skipped.
set_tests_properties(plots PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# Fuzz harnesses (tests/fuzz/harnesses.hpp). fuzz_regressions replays the committed seed
# corpora and every crashing input kept in tests/fuzz/regressions in any build; with
# ROEOPT_FUZZ, one libFuzzer executable per harness (scripts/fuzz.sh runs them).
#
# The sanitizer and fuzz builds link the parsers and the runner against a light library:
# src/io, src/sweep, src/dynamics and the two validate()s, without the solver and the
# numerics above it, so that the fuzzers and the TSan runner tests build in a fraction of the
# full library's time.
if(ROEOPT_FUZZ OR ROEOPT_SANITIZE STREQUAL "thread")
  file(GLOB ROEOPT_LIGHT_SOURCES CONFIGURE_DEPENDS src/core/*.cpp src/io/*.cpp src/sweep/*.cpp src/dynamics/*.cpp
    src/solve/solver_options.cpp src/ocp/problem.cpp)
  add_library(roeopt_light_lib STATIC ${ROEOPT_LIGHT_SOURCES})
  add_dependencies(roeopt_light_lib roeopt_version_header)
  target_include_directories(roeopt_light_lib PUBLIC src ${CMAKE_BINARY_DIR}/generated)
  target_include_directories(roeopt_light_lib PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(roeopt_light_lib PUBLIC Eigen3::Eigen Boost::headers)
  target_link_libraries(roeopt_light_lib PRIVATE $<LINK_ONLY:OpenMP::OpenMP_CXX>)
  target_link_libraries(roeopt_light_lib PRIVATE yaml-cpp ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
  target_compile_options(roeopt_light_lib PRIVATE ${ROEOPT_WARNINGS})
  if(ROEOPT_FUZZ)
    # libFuzzer's coverage feedback on the parsers (not on the full library and tests).
    target_compile_options(roeopt_light_lib PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  set(ROEOPT_FUZZ_LIB roeopt_light_lib)
else()
  set(ROEOPT_FUZZ_LIB roeopt_lib)
endif()
add_library(roeopt_fuzz_harnesses STATIC tests/fuzz/harnesses.cpp)
target_link_libraries(roeopt_fuzz_harnesses PUBLIC ${ROEOPT_FUZZ_LIB})
target_compile_definitions(roeopt_fuzz_harnesses PRIVATE ROEOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(roeopt_fuzz_harnesses PRIVATE ${ROEOPT_WARNINGS})
if(ROEOPT_FUZZ)
  target_compile_options(roeopt_fuzz_harnesses PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(roeopt_fuzz_harnesses INTERFACE -fsanitize=fuzzer-no-link)
endif()
add_executable(roeopt_fuzz_replay tests/fuzz/replay_main.cpp)
target_link_libraries(roeopt_fuzz_replay PRIVATE roeopt_fuzz_harnesses)
target_compile_options(roeopt_fuzz_replay PRIVATE ${ROEOPT_WARNINGS})
add_test(NAME fuzz_regressions COMMAND roeopt_fuzz_replay ${CMAKE_SOURCE_DIR}/tests/fuzz)
set_tests_properties(fuzz_regressions PROPERTIES TIMEOUT 300)
if(ROEOPT_SANITIZE MATCHES "address")
  # The tests that open corrupt HDF5 files meet HDF5's own leak (tests/fuzz/lsan.supp);
  # only the slow unwinder sees the HDF5 frames its suppression names.
  set_tests_properties(fuzz_regressions unit PROPERTIES ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/fuzz/lsan.supp:print_suppressions=0")
endif()
if(ROEOPT_FUZZ)
  foreach(harness case_config sweep_config set_path journal table)
    add_executable(fuzz_${harness} tests/fuzz/fuzz_main.cpp)
    target_compile_definitions(fuzz_${harness} PRIVATE ROEOPT_FUZZ_HARNESS=${harness})
    target_link_libraries(fuzz_${harness} PRIVATE roeopt_fuzz_harnesses)
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
# The TSan run of the sweep runner (tsan preset): the runner's tests, OpenMP through
# LLVM's libomp with its TSan annotations (Archer; tests/README.md, "Sanitizers and presets").
if(ROEOPT_SANITIZE STREQUAL "thread")
  # libgomp is not TSan-instrumented; libomp is not either, but its Archer tool (loaded by
  # OMP_TOOL_LIBRARIES; Debian: libomp-14-dev) tells TSan about its barriers, locks and
  # tasks, and asks for ignore_noninstrumented_modules=1: without it, TSan reports libomp's
  # own allocator (two memsets inside libomp) as a race.
  find_library(ROEOPT_ARCHER archer PATHS /usr/lib/llvm-14/lib REQUIRED)
  add_executable(roeopt_runner_tests tests/main.cpp tests/sweep_test.cpp)
  target_link_libraries(roeopt_runner_tests PRIVATE roeopt_light_lib Catch2::Catch2)
  target_compile_definitions(roeopt_runner_tests PRIVATE
    ROEOPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ROEOPT_BINARY="roeopt-is-not-built-here")
  add_test(NAME sweep_runner_tsan COMMAND roeopt_runner_tests "runner*")
  set_tests_properties(sweep_runner_tsan PROPERTIES TIMEOUT 900 ENVIRONMENT
    "OMP_TOOL_LIBRARIES=${ROEOPT_ARCHER};ARCHER_OPTIONS=verbose=1;TSAN_OPTIONS=halt_on_error=1:history_size=4:ignore_noninstrumented_modules=1")
endif()

# Python: Debian's /usr/bin/python3 (the python3 on PATH may be another interpreter
# without numpy, h5py, xarray). The module `import roeopt` (src/python) is built by
# default when pybind11 and the Python headers are found; it lands in build/python.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG QUIET)
option(ROEOPT_PYTHON "Build the Python module (needs pybind11 and the Python headers)" ON)
set(ROEOPT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
if(ROEOPT_PYTHON AND Python3_Development_FOUND AND pybind11_FOUND)
  # cmd_sweep.cpp: roeopt.sweep runs the CLI's own sweep command (app/commands.hpp).
  pybind11_add_module(roeopt_python MODULE src/python/module.cpp src/app/cmd_sweep.cpp)
  add_dependencies(roeopt_python roeopt_version_header)
  set_target_properties(roeopt_python PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${ROEOPT_PYTHON_DIR}/roeopt)
  target_link_libraries(roeopt_python PRIVATE roeopt_lib)
  # The sweep-table reader it spawns (io/sweep_table.hpp, read_table): this build's roeopt.
  target_compile_definitions(roeopt_python PRIVATE ROEOPT_READER_EXECUTABLE="$<TARGET_FILE:roeopt>")
  add_dependencies(roeopt_python roeopt)
  target_compile_options(roeopt_python PRIVATE ${ROEOPT_WARNINGS})
  file(GLOB ROEOPT_PYTHON_SOURCES CONFIGURE_DEPENDS src/python/roeopt/*.py)
  foreach(source ${ROEOPT_PYTHON_SOURCES})
    get_filename_component(name ${source} NAME)
    configure_file(${source} ${ROEOPT_PYTHON_DIR}/roeopt/${name} COPYONLY)
  endforeach()
  set(ROEOPT_HAVE_PYTHON_MODULE ON)
  message(STATUS "roeopt Python module: ${ROEOPT_PYTHON_DIR} (${Python3_EXECUTABLE})")
else()
  message(STATUS "roeopt Python module: not built (pybind11 or the Python 3 headers not found)")
endif()

if(Python3_Interpreter_FOUND)
  set(ROEOPT_PYTHON_TEST_ENV ROEOPT_BINARY=$<TARGET_FILE:roeopt> ROEOPT_SOURCE_DIR=${CMAKE_SOURCE_DIR}
    PYTHONPATH=${ROEOPT_PYTHON_DIR} PYTHONDONTWRITEBYTECODE=1)
  # The /grid view of sweep tables against /points, xarray and ncdump (tests/python).
  add_test(NAME grid COMMAND ${Python3_EXECUTABLE} -m unittest -v test_grid_view
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
  # Every shipped sweep's table, the rephasing and overnight maps included (46 s of the
  # CI's Release ctest at d57c2bc).
  set_tests_properties(grid PROPERTIES ENVIRONMENT "${ROEOPT_PYTHON_TEST_ENV};ROEOPT_ALL_SWEEPS=1" TIMEOUT 900)
  # Every shipped sweep with the Earth's shadow on (a sun-synchronous chief at RAAN 0 and
  # 150), each axis cut to 5 values (scripts/eclipse-sweeps-check.py, README "Eclipses";
  # 1 to 4 s): fails if any point of any sweep is `failed`.
  add_test(NAME eclipse_sweeps COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/eclipse-sweeps-check.py
    --build ${CMAKE_BINARY_DIR} --reduce 5 --raan-deg 0 150)
  set_tests_properties(eclipse_sweeps PROPERTIES LABELS eclipse_sweeps SKIP_RETURN_CODE 77 TIMEOUT 120)
  if(ROEOPT_HAVE_PYTHON_MODULE)
    add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m unittest -v test_module test_cli_parity test_readme test_ccsds
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python PROPERTIES ENVIRONMENT "${ROEOPT_PYTHON_TEST_ENV}" TIMEOUT 600)
    add_test(NAME examples COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/python/run_examples.py
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(examples PROPERTIES ENVIRONMENT "${ROEOPT_PYTHON_TEST_ENV}" LABELS examples TIMEOUT 600)
  endif()
endif()
