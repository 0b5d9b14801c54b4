idvo_add_test(image SRCS image_io_test.cc LINK_LIBS idvo::image opencv_imgcodecs)
