# Writes roeopt_version.hpp with the current git commit, at build time (not only when
# CMake configures): a build after `git pull` records the commit it was built from in
# every result file. Rewritten only when the text changes, so an unchanged commit
# recompiles nothing. Called by CMakeLists.txt with -DSOURCE_DIR, -DINPUT, -DOUTPUT and
# -DPROJECT_VERSION.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE ROEOPT_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ROEOPT_GIT_COMMIT)
  set(ROEOPT_GIT_COMMIT "unknown")
endif()
configure_file(${INPUT} ${OUTPUT} @ONLY)
