# The Python package `bioquad` (docs/python.md): the nanobind extension bioquad._core, linked with
# bioquad_simcore, the library bioquad_sim links, plus the pure-Python modules in python/bioquad/. In the
# build tree the package is assembled in ${CMAKE_BINARY_DIR}/python/bioquad (what ctest's pytest imports);
# pip (scikit-build-core, pyproject.toml) installs it with the component "python".

find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG QUIET)  # pip's isolated build environment puts it on CMAKE_PREFIX_PATH
if(NOT nanobind_FOUND)
  execute_process(COMMAND ${Python_EXECUTABLE} -m nanobind --cmake_dir OUTPUT_VARIABLE nanobind_ROOT
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_rc)
  if(NOT nanobind_rc EQUAL 0)
    message(FATAL_ERROR "bioquad: BIOQUAD_BUILD_PYTHON needs nanobind for ${Python_EXECUTABLE} "
                        "(scripts/setup.sh installs it into .venv)")
  endif()
  find_package(nanobind CONFIG REQUIRED)
endif()

# A shared module links the static simulator libraries: they must be position independent (the same
# objects serve the CLI; -fPIC does not change a floating-point result).
set_target_properties(${BIOQUAD_SIM_ROOMS} PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(bioquad_py_dir ${CMAKE_BINARY_DIR}/python/bioquad)
# NOMINSIZE: nanobind would compile the module with -Os, and the inline templates it instantiates (the
# cascade, the plant derivative) would then replace the -O3 ones bioquad_simcore runs: the same code as the CLI.
nanobind_add_module(_core NB_STATIC NOMINSIZE src/module.cpp)
target_link_libraries(_core PRIVATE bioquad_simcore bioquad_sim_batch bioquad::bioquad)
# With the Crazyflie firmware (cmake/crazyflie.cmake) the module flies its controllers (cf-*) and is then a
# GPL-3.0 combined work (bioquad.external_code_notice(), docs/crazyflie.md); the wheel is built without it.
if(bioquad_CRAZYFLIE_ENABLED)
  set_target_properties(bioquad_cf_driver bioquad_cf_oot PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(_core PRIVATE bioquad_cf_driver)
  target_compile_definitions(_core PRIVATE BIOQUAD_WITH_CRAZYFLIE=1)
endif()
target_compile_options(_core PRIVATE -Wall -Wextra)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${bioquad_py_dir})

# The pure-Python modules, copied next to the extension so the build tree holds an importable package.
file(GLOB bioquad_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bioquad/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/bioquad/py.typed)
set(bioquad_py_copies)
foreach(src ${bioquad_py_sources})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${bioquad_py_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${bioquad_py_dir}/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND bioquad_py_copies ${bioquad_py_dir}/${name})
endforeach()
add_custom_target(bioquad_python_sources ALL DEPENDS ${bioquad_py_copies})
add_dependencies(_core bioquad_python_sources)

# Type stubs (nanobind's stubgen) so editors complete the extension's API.
nanobind_add_stub(bioquad_core_stub MODULE bioquad._core OUTPUT ${bioquad_py_dir}/_core.pyi
                  PYTHON_PATH ${CMAKE_BINARY_DIR}/python DEPENDS _core bioquad_python_sources)

install(TARGETS _core LIBRARY DESTINATION bioquad COMPONENT python)
install(FILES ${bioquad_py_dir}/_core.pyi DESTINATION bioquad COMPONENT python)

if(BIOQUAD_BUILD_TESTS)
  add_subdirectory(tests)
endif()
