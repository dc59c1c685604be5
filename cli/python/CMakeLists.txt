# cli/python: the Python module `sca` (pybind11) over the C++ library: a package
# folder sca/ holding the compiled sca/_sca*.so, __init__.py, the type stubs
# __init__.pyi and py.typed. In the build tree it lives in
# build/cli/python/sca (PYTHONPATH=build/cli/python); `cmake --install`
# puts it into <prefix>/${SCA_PYTHON_INSTALL_DIR}/sca (cmake/ScaPython.cmake:
# lib/python3.X/dist-packages, on /usr/bin/python3's path for /usr/local and
# /usr). Configured only when pybind11 and Python 3 were found and not in a
# sanitizer build.
set(SCA_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/sca)
pybind11_add_module(sca_python MODULE NO_EXTRAS module.cpp)
set_target_properties(sca_python PROPERTIES OUTPUT_NAME _sca LIBRARY_OUTPUT_DIRECTORY ${SCA_PYTHON_PACKAGE_DIR})
target_link_libraries(sca_python PRIVATE sca_runner $<BUILD_INTERFACE:sca_warnings>)
target_compile_definitions(sca_python PRIVATE SCA_VERSION="${sca_VERSION}")
foreach(f __init__.py __init__.pyi py.typed)
  configure_file(sca/${f} ${SCA_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()
install(TARGETS sca_python LIBRARY DESTINATION ${SCA_PYTHON_INSTALL_DIR}/sca)
install(FILES sca/__init__.py sca/__init__.pyi sca/py.typed DESTINATION ${SCA_PYTHON_INSTALL_DIR}/sca)
