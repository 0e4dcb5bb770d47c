# The Python package's tests (pytest), on the package assembled in the build tree, so they always test
# what this build produced; with BIOQUAD_PYTHON_TESTS_INSTALLED, on the package pip installed from this
# tree (scripts/test.sh installs it first). Their summary line is part of ctest's output (-V not needed:
# the test prints it and ctest's log keeps it; scripts/test.sh shows it).
set(bioquad_pytest_env "BIOQUAD_SIM=$<TARGET_FILE:bioquad_sim>;BIOQUAD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(NOT BIOQUAD_PYTHON_TESTS_INSTALLED)
  list(PREPEND bioquad_pytest_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()
add_test(NAME python_pytest
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${bioquad_pytest_env}" TIMEOUT 600 COST 30)

# The package as pip installed it into the environment (scripts/test.sh installs it first; skipped if not).
add_test(NAME python_installed COMMAND ${Python_EXECUTABLE} -I ${CMAKE_CURRENT_SOURCE_DIR}/installed_check.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python_installed PROPERTIES SKIP_RETURN_CODE 77)

# The self-contained wheel (scripts/install_python.sh --wheel, which scripts/test.sh runs first): manylinux,
# no SUNDIALS or toml++ needed, installs into a fresh venv and flies bit for bit as the CLI (skipped if absent).
add_test(NAME python_wheel
         COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/wheel_check.py ${PROJECT_SOURCE_DIR}/build/wheels
                 $<TARGET_FILE:bioquad_sim>)
set_tests_properties(python_wheel PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
