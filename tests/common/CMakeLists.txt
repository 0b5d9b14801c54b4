idvo_add_test(common SRCS child_process_test.cc error_test.cc fields_test.cc file_io_test.cc geometry_test.cc json_schema_test.cc json_schema_suite_test.cc
                          text_parse_test.cc
              LINK_LIBS idvo::common)
