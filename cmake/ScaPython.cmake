# The Python module (cli/python) and its tests (tests/python) need pybind11
# and Python 3 with its headers. They use Debian's /usr/bin/python3 (where
# python3-numpy and python3-pytest install) even when another python3 comes
# first on PATH. Not in a sanitizer build: an ASan-instrumented module cannot
# load into an uninstrumented interpreter. Sets SCA_PYTHON (ON/OFF).
set(SCA_PYTHON OFF)
if(SCA_SANITIZE)
  message(STATUS "sca: Python module skipped (sanitizer build)")
  return()
endif()
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(SCA_PYTHON ON)
  # Where `cmake --install --prefix P` puts the package, relative to P.
  # Debian's /usr/bin/python3 searches <prefix>/lib/python3.X/dist-packages
  # for prefix /usr/local (sysconfig scheme posix_local) and for /usr; its
  # lib/python3/dist-packages is searched only under /usr (Debian's own
  # packages), not under /usr/local. So `--prefix /usr/local` (or /usr)
  # makes `/usr/bin/python3 -c 'import sca'` work.
  set(SCA_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
      "Install folder of the Python package sca, relative to the prefix")
  message(STATUS "sca: Python module with pybind11 ${pybind11_VERSION}, ${Python3_EXECUTABLE}")
else()
  message(STATUS "sca: Python module skipped (needs pybind11-dev and python3-dev: scripts/install-deps.sh)")
endif()
