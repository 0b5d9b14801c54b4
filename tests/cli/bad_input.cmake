# Runs the real binary on a missing file: expects exit status 1 and one line on stderr.
execute_process(COMMAND ${IDVO} evaluate pose --gt /nonexistent/gt.txt --pred /nonexistent/pred.txt
                RESULT_VARIABLE code ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT code EQUAL 1)
  message(FATAL_ERROR "expected exit 1, got ${code}: ${err}")
endif()
if(NOT err MATCHES "^idvo: error: /nonexistent/gt.txt: cannot open \\([^\n]*\\)\n$")
  message(FATAL_ERROR "unexpected stderr: ${err}")
endif()
if(NOT out STREQUAL "")
  message(FATAL_ERROR "unexpected stdout: ${out}")
endif()
