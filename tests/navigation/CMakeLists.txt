strnav_add_test(navigation_test SOURCES navigator_test.cc LIBS strnav::navigation)
