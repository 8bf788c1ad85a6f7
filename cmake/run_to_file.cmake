# cmake -DOUTPUT=FILE -DCOMMAND="prog;arg;..." -P run_to_file.cmake
# Runs COMMAND and writes its standard output to FILE, failing the build if
# it fails (custom commands have no portable redirection).
execute_process(COMMAND ${COMMAND} OUTPUT_FILE ${OUTPUT}.part RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  file(REMOVE ${OUTPUT}.part)
  message(FATAL_ERROR "${COMMAND} failed: ${result}")
endif()
file(RENAME ${OUTPUT}.part ${OUTPUT})
