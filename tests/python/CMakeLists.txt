# The cmpflow Python package (python/cmpflow, docs/python.md) against what the C++ binary writes:
# each test_*.py runs Debian's python3 -m unittest with the package from the source tree
# (PYTHONPATH) and the cmpflow binary of this build ($CMPFLOW_BIN), whose plugins it finds in the
# build tree. Each test makes its own fixture run (tests/python/fixture.yaml, a few seconds) in a
# temporary directory. Without h5py the tests that read datasets are skipped (CTest: "Skipped").
set(CMPFLOW_PYTHON /usr/bin/python3 CACHE FILEPATH "the Python of the Python package's tests")
if(NOT EXISTS ${CMPFLOW_PYTHON})
  message(WARNING "${CMPFLOW_PYTHON} not found: the Python package's tests are not registered")
  return()
endif()
# The fixture graph needs these plugins (a core-only tree, e.g. the sanitizer build, has none).
foreach(target cmpflow cmpflow_scene cmpflow_primitives cmpflow_learning cmpflow_examples
        cmpflow_common_types model_reference)
  if(NOT TARGET ${target})
    return()
  endif()
endforeach()
file(GLOB cmpflow_python_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
list(SORT cmpflow_python_tests)
foreach(file ${cmpflow_python_tests})
  get_filename_component(unit ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "" unit ${unit})
  add_test(NAME python_${unit}_test
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_SOURCE_DIR}/python
                   CMPFLOW_BIN=$<TARGET_FILE:cmpflow> PYTHONDONTWRITEBYTECODE=1
                   CMPFLOW_MODEL_REFERENCE=$<TARGET_FILE:model_reference>
                   ${CMPFLOW_PYTHON} -m unittest -v test_${unit}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${unit}_test PROPERTIES TIMEOUT 120 LABELS python
                       SKIP_REGULAR_EXPRESSION "h5py is not installed")
endforeach()
