# tests for `sca view`: the page's scene data against the trace, and the page
# in headless Chromium (skipped when /usr/bin/chromium is absent).
find_package(ZLIB REQUIRED)
sca_add_test(test_viewer test_viewer.cpp)
target_link_libraries(test_viewer PRIVATE ZLIB::ZLIB)
add_dependencies(test_viewer sca)
sca_add_test(test_viewer_png test_png_decode.cpp)
target_link_libraries(test_viewer_png PRIVATE ZLIB::ZLIB)
