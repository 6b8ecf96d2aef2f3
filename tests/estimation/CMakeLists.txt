strnav_add_test(estimation_test SOURCES tum_io_test.cc LIBS strnav::estimation)
